//! The MLP velocity field (see the [module docs](super) for the architecture).

use super::blob::{self, Cursor, Header, MlpHparams};
use super::quant::{Linear, Matrix};
use super::{MAX_LAYERS, VelocityField, check_args, time_features};
use crate::{Error, Vec2};

#[derive(Debug, Clone, Copy)]
struct Layer<'a> {
    lin: Linear<'a>,
    cond: Matrix<'a>,
}

/// The MLP velocity field, reading its weights in place from a blob.
#[derive(Debug, Clone)]
pub struct Mlp<'a> {
    hp: MlpHparams,
    layers: heapless::Vec<Layer<'a>, MAX_LAYERS>,
    out: Linear<'a>,
    int8: bool,
}

impl<'a> Mlp<'a> {
    /// Parses an MLP blob (see [`blob`](super::blob)); any other blob gives `InvalidModel`.
    pub fn from_blob(bytes: &'a [u8]) -> Result<Self, Error> {
        let h = blob::parse_header(bytes)?;
        if h.arch != blob::ARCH_MLP {
            return Err(Error::InvalidModel);
        }
        Self::from_header(&h)
    }

    pub(crate) fn from_header(h: &Header<'a>) -> Result<Self, Error> {
        let mut hp = [0u32; blob::MLP_HPARAMS];
        if h.n_hparams() != hp.len() {
            return Err(Error::InvalidModel);
        }
        for (i, v) in hp.iter_mut().enumerate() {
            *v = h.hp(i);
        }
        let p = blob::check_mlp(&hp)?;
        if h.n_tensors != blob::tensor_count(blob::ARCH_MLP, &hp)? {
            return Err(Error::InvalidModel);
        }
        let mut c = Cursor::new(h);
        let e = 2 * p.n_freq + 1;
        let mut layers = heapless::Vec::new();
        for i in 0..p.layers {
            let cin = if i == 0 { 2 * p.max_len + 2 } else { p.hidden };
            let lin = c.linear(p.hidden, cin)?;
            let cond = c.matrix(p.hidden, e)?;
            layers.push(Layer { lin, cond }).map_err(|_| Error::InvalidModel)?;
        }
        let out = c.linear(2 * p.max_len, p.hidden)?;
        c.finish(h.n_tensors)?;
        Ok(Self { hp: p, layers, out, int8: h.format == blob::FORMAT_INT8 })
    }

    /// The hyper-parameters.
    pub fn hparams(&self) -> MlpHparams {
        self.hp
    }

    /// `true` for int8 weights.
    pub fn is_int8(&self) -> bool {
        self.int8
    }

    /// Parameters (weights and biases).
    pub fn param_count(&self) -> usize {
        let p = &self.hp;
        let e = 2 * p.n_freq + 1;
        let first = p.hidden * (2 * p.max_len + 2 + 1 + e);
        let rest = (p.layers - 1) * p.hidden * (p.hidden + 1 + e);
        first + rest + 2 * p.max_len * (p.hidden + 1)
    }

    /// Multiply-adds per sequence of length `len` (the per-batch conditioning work excluded).
    pub fn macs(&self, len: usize) -> usize {
        let p = &self.hp;
        p.hidden * 2 * len + (p.layers - 1) * p.hidden * p.hidden + 2 * len * p.hidden
    }

    fn cond_len(&self) -> usize {
        2 * self.hp.n_freq + 1
    }
}

#[inline]
fn relu(x: f32) -> f32 {
    if x > 0.0 { x } else { 0.0 }
}

impl VelocityField for Mlp<'_> {
    fn max_len(&self) -> usize {
        self.hp.max_len
    }

    fn scratch_len(&self, len: usize) -> usize {
        // per-layer biases | conditioning features | input | two hidden buffers | output
        self.hp.layers * self.hp.hidden + self.cond_len() + 2 * len + 2 * self.hp.hidden + 2 * len
    }

    fn eval_batch(
        &self,
        z: &[Vec2],
        len: usize,
        goal: Vec2,
        tau: f32,
        out: &mut [Vec2],
        scratch: &mut [f32],
    ) -> Result<(), Error> {
        let p = self.hp;
        let batch = check_args(z, len, p.max_len, goal, tau, out, scratch.len(), self.scratch_len(len))?;
        let (hd, nl) = (p.hidden, p.layers);
        let (cb, rest) = scratch.split_at_mut(nl * hd);
        let (e, rest) = rest.split_at_mut(self.cond_len());
        let (x, rest) = rest.split_at_mut(2 * len);
        let (ha, rest) = rest.split_at_mut(hd);
        let (hb, rest) = rest.split_at_mut(hd);
        let y = &mut rest[..2 * len];

        // Once per batch: conditioning features and every layer's effective bias.
        let nf2 = 2 * p.n_freq;
        time_features(tau, &mut e[..nf2]);
        e[nf2] = len as f32 / p.max_len as f32;
        let gcol = 2 * p.max_len;
        for (i, layer) in self.layers.iter().enumerate() {
            let cbi = &mut cb[i * hd..(i + 1) * hd];
            for (r, v) in cbi.iter_mut().enumerate() {
                let mut s = layer.lin.b.get(r) + layer.cond.row_dot(r, 0, e);
                if i == 0 {
                    s += layer.lin.w.at(r, gcol) * goal.x + layer.lin.w.at(r, gcol + 1) * goal.y;
                }
                *v = s;
            }
        }

        for (zs, os) in z.chunks_exact(len).zip(out.chunks_exact_mut(len)).take(batch) {
            for (pair, v) in x.chunks_exact_mut(2).zip(zs) {
                pair[0] = v.x;
                pair[1] = v.y;
            }
            let first = &self.layers[0];
            for (r, h) in ha.iter_mut().enumerate() {
                *h = relu(cb[r] + first.lin.w.row_dot(r, 0, x));
            }
            let (mut cur, mut nxt) = (&mut *ha, &mut *hb);
            for (i, layer) in self.layers.iter().enumerate().skip(1) {
                let cbi = &cb[i * hd..(i + 1) * hd];
                for (r, h) in nxt.iter_mut().enumerate() {
                    *h = relu(cbi[r] + layer.lin.w.row_dot(r, 0, cur));
                }
                core::mem::swap(&mut cur, &mut nxt);
            }
            self.out.w.matvec(cur, Some(self.out.b), y);
            for (o, pair) in os.iter_mut().zip(y.chunks_exact(2)) {
                *o = Vec2::new(pair[0], pair[1]);
            }
        }
        Ok(())
    }
}
