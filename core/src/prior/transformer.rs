//! The small transformer velocity field (see the [module docs](super) for the architecture).

use super::blob::{self, Cursor, Header, TransformerHparams};
use super::quant::{F32s, Linear};
use super::{MAX_LAYERS, VelocityField, check_args, positional_encoding, time_features};
use crate::{BlobError, Error, Vec2};

/// LayerNorm epsilon (PyTorch and candle default).
pub(crate) const LN_EPS: f32 = 1e-5;

#[derive(Debug, Clone, Copy)]
struct Norm<'a> {
    g: F32s<'a>,
    b: F32s<'a>,
}

impl Norm<'_> {
    /// Two-pass LayerNorm of `x` into `y`.
    fn apply(&self, x: &[f32], y: &mut [f32]) {
        let d = x.len() as f32;
        let mut s = 0.0f32;
        for &v in x {
            s += v;
        }
        let mean = s / d;
        let mut q = 0.0f32;
        for &v in x {
            let c = v - mean;
            q += c * c;
        }
        let inv = 1.0 / crate::math::lanes::sqrt(q / d + LN_EPS);
        for (i, (o, &v)) in y.iter_mut().zip(x).enumerate() {
            *o = (v - mean) * inv * self.g.get(i) + self.b.get(i);
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Layer<'a> {
    time: Linear<'a>,
    ln1: Norm<'a>,
    qkv: Linear<'a>,
    proj: Linear<'a>,
    ln2: Norm<'a>,
    ff1: Linear<'a>,
    ff2: Linear<'a>,
}

/// The transformer velocity field, reading its weights in place from a blob.
#[derive(Debug, Clone)]
pub struct Transformer<'a> {
    hp: TransformerHparams,
    traj_in: Linear<'a>,
    start_in: Linear<'a>,
    goal_in: Linear<'a>,
    time1: Linear<'a>,
    time2: Linear<'a>,
    layers: heapless::Vec<Layer<'a>, MAX_LAYERS>,
    ln_f: Norm<'a>,
    out: Linear<'a>,
    int8: bool,
}

#[inline]
fn relu(x: f32) -> f32 {
    if x > 0.0 { x } else { 0.0 }
}

#[inline]
fn silu(x: f32) -> f32 {
    x / (1.0 + libm::expf(-x))
}

impl<'a> Transformer<'a> {
    /// Parses a transformer blob (see [`blob`](super::blob)); any other blob gives the [`BlobError`] that says why.
    pub fn from_blob(bytes: &'a [u8]) -> Result<Self, BlobError> {
        let h = blob::parse_header(bytes)?;
        if h.arch != blob::ARCH_TRANSFORMER {
            return Err(BlobError::Architecture);
        }
        Self::from_header(&h)
    }

    pub(crate) fn from_header(h: &Header<'a>) -> Result<Self, BlobError> {
        let mut hp = [0u32; blob::TRANSFORMER_HPARAMS];
        if h.n_hparams() != hp.len() {
            return Err(BlobError::Hyperparameters);
        }
        for (i, v) in hp.iter_mut().enumerate() {
            *v = h.hp(i);
        }
        let p = blob::check_transformer(&hp)?;
        if h.n_tensors != blob::tensor_count(blob::ARCH_TRANSFORMER, &hp)? {
            return Err(BlobError::TensorCount);
        }
        let mut c = Cursor::new(h);
        let d = p.d;
        let traj_in = c.linear(d, 2)?;
        let start_in = c.linear(d, 2)?;
        let goal_in = c.linear(d, 2)?;
        let time1 = c.linear(p.d_time, 2 * p.n_freq)?;
        let time2 = c.linear(d, p.d_time)?;
        let mut layers = heapless::Vec::new();
        for _ in 0..p.layers {
            let time = c.linear(d, d)?;
            let ln1 = Norm { g: c.vector(d)?, b: c.vector(d)? };
            let qkv = c.linear(3 * d, d)?;
            let proj = c.linear(d, d)?;
            let ln2 = Norm { g: c.vector(d)?, b: c.vector(d)? };
            let ff1 = c.linear(p.d_ff, d)?;
            let ff2 = c.linear(d, p.d_ff)?;
            layers.push(Layer { time, ln1, qkv, proj, ln2, ff1, ff2 }).map_err(|_| BlobError::Capacity)?;
        }
        let ln_f = Norm { g: c.vector(d)?, b: c.vector(d)? };
        let out = c.linear(2, d)?;
        c.finish(h.n_tensors)?;
        Ok(Self {
            hp: p,
            traj_in,
            start_in,
            goal_in,
            time1,
            time2,
            layers,
            ln_f,
            out,
            int8: h.format == blob::FORMAT_INT8,
        })
    }

    /// The hyper-parameters.
    pub fn hparams(&self) -> TransformerHparams {
        self.hp
    }

    /// `true` for int8 weights.
    pub fn is_int8(&self) -> bool {
        self.int8
    }

    /// Parameters (weights, biases, norm parameters).
    pub fn param_count(&self) -> usize {
        let p = &self.hp;
        let d = p.d;
        let emb = 3 * (2 * d + d) + p.d_time * (2 * p.n_freq + 1) + d * (p.d_time + 1);
        let layer = d * (d + 1) + 2 * d + 3 * d * (d + 1) + d * (d + 1) + 2 * d + p.d_ff * (d + 1) + d * (p.d_ff + 1);
        emb + p.layers * layer + 2 * d + 2 * (d + 1)
    }

    /// Multiply-adds per sequence of length `len` (the per-batch flow-time work excluded).
    pub fn macs(&self, len: usize) -> usize {
        let p = &self.hp;
        let (d, n) = (p.d, len + 2);
        let per_token = 3 * d * d + d * d + 2 * d * p.d_ff;
        let attention = 2 * n * n * d;
        2 * d * len + p.layers * (n * per_token + attention) + 2 * d * len
    }

    fn tokens(len: usize) -> usize {
        len + 2
    }
}

impl VelocityField for Transformer<'_> {
    fn max_len(&self) -> usize {
        self.hp.max_len
    }

    fn scratch_len(&self, len: usize) -> usize {
        self.hp.scratch_len(len)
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
        let (d, n, nl, dff) = (p.d, Self::tokens(len), p.layers, p.d_ff);
        let (tf, rest) = scratch.split_at_mut(2 * p.n_freq);
        let (th, rest) = rest.split_at_mut(p.d_time);
        let (tvec, rest) = rest.split_at_mut(nl * d);
        let (sg, rest) = rest.split_at_mut(2 * d);
        let (pe, rest) = rest.split_at_mut(len * d);
        let (x, rest) = rest.split_at_mut(n * d);
        let (hn, rest) = rest.split_at_mut(n * d);
        let (qkv, rest) = rest.split_at_mut(3 * n * d);
        let (att, rest) = rest.split_at_mut(n * d);
        let (ff, rest) = rest.split_at_mut(n * dff);
        let sc = &mut rest[..n];

        // Once per batch: flow-time embedding, its per-layer projections, start and goal
        // tokens, positional encodings.
        time_features(tau, tf);
        self.time1.forward(tf, th);
        th.iter_mut().for_each(|v| *v = silu(*v));
        let temb = &mut sg[..d];
        self.time2.forward(th, temb);
        for (l, layer) in self.layers.iter().enumerate() {
            layer.time.forward(&sg[..d], &mut tvec[l * d..(l + 1) * d]);
        }
        // start token: Linear(2→d) of the origin is its bias.
        let (st, gt) = sg.split_at_mut(d);
        self.start_in.forward(&[0.0, 0.0], st);
        self.goal_in.forward(&[goal.x, goal.y], gt);
        for (t, row) in pe.chunks_exact_mut(d).enumerate() {
            positional_encoding(t, row);
        }

        let dh = d / p.heads;
        let inv_sqrt = 1.0 / crate::math::lanes::sqrt(dh as f32);
        for (zs, os) in z.chunks_exact(len).zip(out.chunks_exact_mut(len)).take(batch) {
            // Embed.
            x[..d].copy_from_slice(st);
            for (t, v) in zs.iter().enumerate() {
                let row = &mut x[(1 + t) * d..(2 + t) * d];
                self.traj_in.forward(&[v.x, v.y], row);
                for (r, &e) in row.iter_mut().zip(&pe[t * d..(t + 1) * d]) {
                    *r += e;
                }
            }
            x[(n - 1) * d..].copy_from_slice(gt);

            for (l, layer) in self.layers.iter().enumerate() {
                let tv = &tvec[l * d..(l + 1) * d];
                for (i, row) in x.chunks_exact_mut(d).enumerate() {
                    for (r, &a) in row.iter_mut().zip(tv) {
                        *r += a;
                    }
                    layer.ln1.apply(row, &mut hn[i * d..(i + 1) * d]);
                    layer.qkv.forward(&hn[i * d..(i + 1) * d], &mut qkv[i * 3 * d..(i + 1) * 3 * d]);
                }
                // Attention, head by head.
                for h in 0..p.heads {
                    let o = h * dh;
                    for i in 0..n {
                        let q = &qkv[i * 3 * d + o..i * 3 * d + o + dh];
                        let mut m = f32::NEG_INFINITY;
                        for (j, s) in sc.iter_mut().enumerate() {
                            let k = &qkv[j * 3 * d + d + o..j * 3 * d + d + o + dh];
                            let mut acc = 0.0f32;
                            for (a, b) in q.iter().zip(k) {
                                acc += a * b;
                            }
                            *s = acc * inv_sqrt;
                            if *s > m {
                                m = *s;
                            }
                        }
                        let mut sum = 0.0f32;
                        for s in sc.iter_mut() {
                            *s = libm::expf(*s - m);
                            sum += *s;
                        }
                        let inv = 1.0 / sum;
                        let a = &mut att[i * d + o..i * d + o + dh];
                        a.iter_mut().for_each(|v| *v = 0.0);
                        for (j, &s) in sc.iter().enumerate() {
                            let w = s * inv;
                            let v = &qkv[j * 3 * d + 2 * d + o..j * 3 * d + 2 * d + o + dh];
                            for (ai, &vi) in a.iter_mut().zip(v) {
                                *ai += w * vi;
                            }
                        }
                    }
                }
                for i in 0..n {
                    let hrow = &mut hn[i * d..(i + 1) * d];
                    layer.proj.forward(&att[i * d..(i + 1) * d], hrow);
                    let row = &mut x[i * d..(i + 1) * d];
                    for (r, &a) in row.iter_mut().zip(hrow.iter()) {
                        *r += a;
                    }
                    layer.ln2.apply(row, hrow);
                    let frow = &mut ff[i * dff..(i + 1) * dff];
                    layer.ff1.forward(hrow, frow);
                    frow.iter_mut().for_each(|v| *v = relu(*v));
                    layer.ff2.forward(frow, hrow);
                    for (r, &a) in row.iter_mut().zip(hrow.iter()) {
                        *r += a;
                    }
                }
            }
            for (t, o) in os.iter_mut().enumerate() {
                let row = &x[(1 + t) * d..(2 + t) * d];
                let hrow = &mut hn[..d];
                self.ln_f.apply(row, hrow);
                let mut y = [0.0f32; 2];
                self.out.forward(hrow, &mut y);
                *o = Vec2::new(y[0], y[1]);
            }
        }
        Ok(())
    }
}
