//! candle versions of the two velocity fields, mirroring `flowmppi_core::prior` exactly (same
//! tensor names, shapes, features and operation order up to summation order), so that an
//! exported blob evaluates in the core like the trained network does here.

use super::config::{Arch, MAX_LEN, MlpConfig, TransformerConfig};
use candle_core::{D, DType, Device, Module, Result, Tensor};
use candle_nn::{Init, Linear, VarBuilder, linear, linear_no_bias};
use flowmppi_core::prior::{positional_encoding, time_features};

/// The conditioning inputs of a batch, built on the host with the core's feature functions.
#[derive(Debug)]
pub struct Cond {
    /// Scaled goals, (B, 2).
    pub goal: Tensor,
    /// Flow-time features (B, 2·n_freq) ++ for the MLP the length feature L/80, (B, E).
    pub feats: Tensor,
}

impl Cond {
    /// Builds the conditioning of `taus.len()` samples of length `len`.
    pub fn new(arch: &Arch, goals: &[[f32; 2]], taus: &[f32], len: usize, dev: &Device) -> Result<Self> {
        let b = taus.len();
        let (nf, extra) = match arch {
            Arch::Mlp(m) => (m.n_freq, 1),
            Arch::Transformer(t) => (t.n_freq, 0),
        };
        let e = 2 * nf + extra;
        let mut f = vec![0.0f32; b * e];
        for (row, &tau) in f.chunks_exact_mut(e).zip(taus) {
            time_features(tau, &mut row[..2 * nf]);
            if extra == 1 {
                row[2 * nf] = len as f32 / MAX_LEN as f32;
            }
        }
        let g: Vec<f32> = goals.iter().flat_map(|g| [g[0], g[1]]).collect();
        Ok(Self { goal: Tensor::from_vec(g, (b, 2), dev)?, feats: Tensor::from_vec(f, (b, e), dev)? })
    }
}

/// The MLP velocity field (see `flowmppi_core::prior` for the architecture).
pub struct MlpNet {
    layers: Vec<(Linear, Linear, Linear)>,
    out: Linear,
    skip: Linear,
}

impl MlpNet {
    /// Creates (or, with a loaded VarMap, looks up) the variables.
    pub fn new(c: &MlpConfig, vb: VarBuilder) -> Result<Self> {
        let e = 2 * c.n_freq + 1;
        let mut layers = Vec::new();
        for i in 0..c.layers {
            let cin = if i == 0 { 2 * MAX_LEN + 2 } else { c.hidden };
            let vbi = vb.pp(format!("layers.{i}"));
            let lin = linear(cin, c.hidden, vbi.clone())?;
            let cond = linear_no_bias(e, c.hidden, vbi.pp("cond"))?;
            let gain = linear_no_bias(e, c.hidden, vbi.pp("gain"))?;
            layers.push((lin, cond, gain));
        }
        let out = linear(c.hidden, 2 * MAX_LEN, vb.pp("out"))?;
        let skip = linear(e, 2 * MAX_LEN, vb.pp("skip"))?;
        Ok(Self { layers, out, skip })
    }

    /// `z`: (B, L, 2) scaled velocities → (B, L, 2) velocity field.
    pub fn forward(&self, z: &Tensor, cond: &Cond) -> Result<Tensor> {
        let (b, l, _) = z.dims3()?;
        let zp = if l < MAX_LEN { z.pad_with_zeros(1, 0, MAX_LEN - l)? } else { z.clone() };
        let zf = zp.reshape((b, 2 * MAX_LEN))?;
        let x = Tensor::cat(&[zf.clone(), cond.goal.clone()], 1)?;
        let mut h = x;
        for (lin, c, g) in &self.layers {
            let gain = (g.forward(&cond.feats)? + 1.0)?;
            h = ((lin.forward(&h)? + c.forward(&cond.feats)?)? * gain)?.relu()?;
        }
        let y = (self.out.forward(&h)? + (self.skip.forward(&cond.feats)? * zf)?)?;
        y.reshape((b, MAX_LEN, 2))?.narrow(1, 0, l)
    }
}

struct Norm {
    g: Tensor,
    b: Tensor,
}

impl Norm {
    fn new(d: usize, vb: VarBuilder) -> Result<Self> {
        Ok(Self {
            g: vb.get_with_hints(d, "weight", Init::Const(1.0))?,
            b: vb.get_with_hints(d, "bias", Init::Const(0.0))?,
        })
    }
    fn forward(&self, x: &Tensor) -> Result<Tensor> {
        candle_nn::ops::layer_norm_slow(x, &self.g, &self.b, 1e-5)
    }
}

struct EncLayer {
    time: Linear,
    ln1: Norm,
    qkv: Linear,
    proj: Linear,
    ln2: Norm,
    ff1: Linear,
    ff2: Linear,
}

/// The small transformer velocity field (see `flowmppi_core::prior`).
pub struct TransformerNet {
    c: TransformerConfig,
    traj_in: Linear,
    start_in: Linear,
    goal_in: Linear,
    time1: Linear,
    time2: Linear,
    layers: Vec<EncLayer>,
    ln_f: Norm,
    out: Linear,
    pe: Tensor,
}

impl TransformerNet {
    /// Creates (or looks up) the variables.
    pub fn new(c: &TransformerConfig, vb: VarBuilder) -> Result<Self> {
        let d = c.d_model;
        let mut layers = Vec::new();
        for i in 0..c.layers {
            let v = vb.pp(format!("enc.{i}"));
            layers.push(EncLayer {
                time: linear(d, d, v.pp("time"))?,
                ln1: Norm::new(d, v.pp("ln1"))?,
                qkv: linear(d, 3 * d, v.pp("qkv"))?,
                proj: linear(d, d, v.pp("proj"))?,
                ln2: Norm::new(d, v.pp("ln2"))?,
                ff1: linear(d, c.d_ff, v.pp("ff1"))?,
                ff2: linear(c.d_ff, d, v.pp("ff2"))?,
            });
        }
        let mut pe = vec![0.0f32; MAX_LEN * d];
        for (t, row) in pe.chunks_exact_mut(d).enumerate() {
            positional_encoding(t, row);
        }
        Ok(Self {
            c: *c,
            traj_in: linear(2, d, vb.pp("traj_in"))?,
            start_in: linear(2, d, vb.pp("start_in"))?,
            goal_in: linear(2, d, vb.pp("goal_in"))?,
            time1: linear(2 * c.n_freq, c.d_time, vb.pp("time1"))?,
            time2: linear(c.d_time, d, vb.pp("time2"))?,
            layers,
            ln_f: Norm::new(d, vb.pp("ln_f"))?,
            out: linear(d, 2, vb.pp("out"))?,
            pe: Tensor::from_vec(pe, (MAX_LEN, d), vb.device())?,
        })
    }

    /// `z`: (B, L, 2) scaled velocities → (B, L, 2) velocity field.
    pub fn forward(&self, z: &Tensor, cond: &Cond) -> Result<Tensor> {
        let (b, l, _) = z.dims3()?;
        let (d, h) = (self.c.d_model, self.c.heads);
        let dh = d / h;
        let n = l + 2;
        let traj = self.traj_in.forward(z)?.broadcast_add(&self.pe.narrow(0, 0, l)?)?;
        let start = self.start_in.forward(&Tensor::zeros((b, 1, 2), DType::F32, z.device())?)?;
        let goal = self.goal_in.forward(&cond.goal.unsqueeze(1)?)?;
        let mut x = Tensor::cat(&[start, traj, goal], 1)?;
        let temb = self.time2.forward(&self.time1.forward(&cond.feats)?.silu()?)?;
        let scale = 1.0 / (dh as f64).sqrt();
        for layer in &self.layers {
            x = x.broadcast_add(&layer.time.forward(&temb)?.unsqueeze(1)?)?;
            let qkv = layer.qkv.forward(&layer.ln1.forward(&x)?)?;
            let split = |i: usize| -> Result<Tensor> {
                qkv.narrow(2, i * d, d)?.reshape((b, n, h, dh))?.transpose(1, 2)?.contiguous()
            };
            let (q, k, v) = (split(0)?, split(1)?, split(2)?);
            let s = (q.matmul(&k.t()?.contiguous()?)? * scale)?;
            let p = candle_nn::ops::softmax(&s, D::Minus1)?;
            let a = p.matmul(&v)?.transpose(1, 2)?.reshape((b, n, d))?;
            x = (x + layer.proj.forward(&a)?)?;
            let f = layer.ff2.forward(&layer.ff1.forward(&layer.ln2.forward(&x)?)?.relu()?)?;
            x = (x + f)?;
        }
        let y = self.ln_f.forward(&x.narrow(1, 1, l)?.contiguous()?)?;
        self.out.forward(&y)
    }
}

/// Either network.
pub enum Net {
    /// The MLP.
    Mlp(MlpNet),
    /// The transformer.
    Transformer(TransformerNet),
}

impl Net {
    /// Builds the network of `arch` on `vb`.
    pub fn new(arch: &Arch, vb: VarBuilder) -> Result<Self> {
        Ok(match arch {
            Arch::Mlp(c) => Net::Mlp(MlpNet::new(c, vb)?),
            Arch::Transformer(c) => Net::Transformer(TransformerNet::new(c, vb)?),
        })
    }

    /// `z`: (B, L, 2) → (B, L, 2).
    pub fn forward(&self, z: &Tensor, cond: &Cond) -> Result<Tensor> {
        match self {
            Net::Mlp(m) => m.forward(z, cond),
            Net::Transformer(t) => t.forward(z, cond),
        }
    }
}
