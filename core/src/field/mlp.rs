//! The MLP velocity field (see the [module docs](super) for the architecture).

use super::blob::{self, Cursor, Header, MlpHparams};
use super::quant::{Linear, Matrix};
use super::{MAX_LAYERS, VelocityField, check_args, time_features};
use crate::{Error, Vec2};

#[derive(Debug, Clone, Copy)]
struct Layer<'a> {
    lin: Linear<'a>,
    cond: Matrix<'a>,
    gain: Matrix<'a>,
}

/// The MLP velocity field, reading its weights in place from a blob.
#[derive(Debug, Clone)]
pub struct Mlp<'a> {
    hp: MlpHparams,
    layers: heapless::Vec<Layer<'a>, MAX_LAYERS>,
    out: Linear<'a>,
    skip: Linear<'a>,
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
            let gain = c.matrix(p.hidden, e)?;
            layers.push(Layer { lin, cond, gain }).map_err(|_| Error::InvalidModel)?;
        }
        let out = c.linear(2 * p.max_len, p.hidden)?;
        let skip = c.linear(2 * p.max_len, e)?;
        c.finish(h.n_tensors)?;
        Ok(Self { hp: p, layers, out, skip, int8: h.format == blob::FORMAT_INT8 })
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
        let first = p.hidden * (2 * p.max_len + 2 + 1 + 2 * e);
        let rest = (p.layers - 1) * p.hidden * (p.hidden + 1 + 2 * e);
        first + rest + 2 * p.max_len * (p.hidden + 1) + 2 * p.max_len * (e + 1)
    }

    /// Multiply-adds per sequence of length `len` (the per-batch conditioning work excluded).
    pub fn macs(&self, len: usize) -> usize {
        let p = &self.hp;
        p.hidden * 2 * len + (p.layers - 1) * p.hidden * p.hidden + 2 * len * p.hidden + p.layers * p.hidden + 2 * len
    }

    fn cond_len(&self) -> usize {
        2 * self.hp.n_freq + 1
    }
}

/// Samples evaluated together (each weight row is loaded once per group).
const GROUP: usize = 4;

/// Working buffers of one call.
struct Bufs<'s> {
    cb: &'s [f32],
    gn: &'s [f32],
    sk: &'s [f32],
    x: &'s mut [f32],
    ha: &'s mut [f32],
    hb: &'s mut [f32],
    y: &'s mut [f32],
}

fn split<const G: usize>(b: &[f32], n: usize) -> [&[f32]; G] {
    core::array::from_fn(|s| &b[s * n..(s + 1) * n])
}

impl Mlp<'_> {
    /// Evaluates `G` samples (`zs`: G·len) sharing every weight load; per sample the result is
    /// bit-identical for any `G`.
    #[inline(always)]
    fn forward_group<const G: usize>(&self, len: usize, zs: &[Vec2], os: &mut [Vec2], b: &mut Bufs<'_>) {
        let hd = self.hp.hidden;
        let l2 = 2 * len;
        for (pair, v) in b.x[..G * l2].chunks_exact_mut(2).zip(zs) {
            pair[0] = v.x;
            pair[1] = v.y;
        }
        let first = &self.layers[0];
        {
            let xs = split::<G>(b.x, l2);
            for r in 0..hd {
                let d = first.lin.w.row_dot_g::<G>(r, xs);
                for s in 0..G {
                    b.ha[s * hd + r] = relu((b.cb[r] + d[s]) * b.gn[r]);
                }
            }
        }
        let mut in_a = true;
        for (i, layer) in self.layers.iter().enumerate().skip(1) {
            let (src, dst) = if in_a { (&*b.ha, &mut *b.hb) } else { (&*b.hb, &mut *b.ha) };
            let xs = split::<G>(src, hd);
            let (cbi, gni) = (&b.cb[i * hd..(i + 1) * hd], &b.gn[i * hd..(i + 1) * hd]);
            for r in 0..hd {
                let d = layer.lin.w.row_dot_g::<G>(r, xs);
                for s in 0..G {
                    dst[s * hd + r] = relu((cbi[r] + d[s]) * gni[r]);
                }
            }
            in_a = !in_a;
        }
        let h = if in_a { &*b.ha } else { &*b.hb };
        let hs = split::<G>(h, hd);
        for r in 0..l2 {
            let d = self.out.w.row_dot_g::<G>(r, hs);
            let bias = self.out.b.get(r);
            for s in 0..G {
                b.y[s * l2 + r] = d[s] + bias + b.sk[r] * b.x[s * l2 + r];
            }
        }
        for (o, pair) in os[..G * len].iter_mut().zip(b.y[..G * l2].chunks_exact(2)) {
            *o = Vec2::new(pair[0], pair[1]);
        }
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
        // per-layer biases and gains | conditioning features | skip coefficients | then for a
        // group of GROUP samples: input | two hidden buffers | output
        2 * self.hp.layers * self.hp.hidden + self.cond_len() + 2 * len + GROUP * (4 * len + 2 * self.hp.hidden)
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
        let (gn, rest) = rest.split_at_mut(nl * hd);
        let (e, rest) = rest.split_at_mut(self.cond_len());
        let (sk, rest) = rest.split_at_mut(2 * len);
        let (x, rest) = rest.split_at_mut(GROUP * 2 * len);
        let (ha, rest) = rest.split_at_mut(GROUP * hd);
        let (hb, rest) = rest.split_at_mut(GROUP * hd);
        let y = &mut rest[..GROUP * 2 * len];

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
            for (r, v) in gn[i * hd..(i + 1) * hd].iter_mut().enumerate() {
                *v = 1.0 + layer.gain.row_dot(r, 0, e);
            }
        }
        self.skip.w.matvec(e, Some(self.skip.b), sk);

        let mut bufs = Bufs { cb, gn, sk, x, ha, hb, y };
        let n = batch * len;
        let (z, out) = (&z[..n], &mut out[..n]);
        let groups = batch / GROUP;
        let (zg, z1) = z.split_at(groups * GROUP * len);
        let (og, o1) = out.split_at_mut(groups * GROUP * len);
        for (zs, os) in zg.chunks_exact(GROUP * len).zip(og.chunks_exact_mut(GROUP * len)) {
            self.forward_group::<GROUP>(len, zs, os, &mut bufs);
        }
        for (zs, os) in z1.chunks_exact(len).zip(o1.chunks_exact_mut(len)) {
            self.forward_group::<1>(len, zs, os, &mut bufs);
        }
        Ok(())
    }
}
