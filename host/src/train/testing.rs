//! Helpers for the cross-crate equivalence tests (`tests/tests/field_*.rs`): random networks,
//! their blobs, and the candle forward pass on core-shaped inputs.

use super::config::{Arch, MAX_LEN, MlpConfig, TransformerConfig};
use super::export::{build_blob, varmap_tensors};
use super::model::{Cond, Net};
use super::trainer::{init_net, sorted_vars};
use anyhow::Result;
use candle_core::{Device, Tensor};
use candle_nn::VarMap;
use flowmppi_core::Vec2;
use flowmppi_core::prior::blob;
use flowmppi_core::rng::Xoshiro128pp;

/// A small MLP config for tests.
pub fn small_mlp() -> Arch {
    Arch::Mlp(MlpConfig { hidden: 48, layers: 3, n_freq: 4 })
}

/// A small transformer config for tests.
pub fn small_transformer() -> Arch {
    Arch::Transformer(TransformerConfig { d_model: 16, layers: 2, heads: 2, d_ff: 24, n_freq: 4, d_time: 16 })
}

/// Architecture tag and hyper-parameters of `arch` in blob order.
pub fn hparams(arch: &Arch) -> (u8, Vec<u32>) {
    match arch {
        Arch::Mlp(m) => (blob::ARCH_MLP, vec![MAX_LEN as u32, m.hidden as u32, m.layers as u32, m.n_freq as u32]),
        Arch::Transformer(t) => (
            blob::ARCH_TRANSFORMER,
            vec![
                MAX_LEN as u32,
                t.d_model as u32,
                t.layers as u32,
                t.heads as u32,
                t.d_ff as u32,
                t.n_freq as u32,
                t.d_time as u32,
            ],
        ),
    }
}

/// A network whose every variable (biases and norms included) is random, so that every
/// path of the inference is exercised.
pub fn random_net(arch: &Arch, seed: u64) -> Result<(VarMap, Net)> {
    let dev = Device::Cpu;
    let (vm, net) = init_net(arch, seed, &dev)?;
    let mut u = Xoshiro128pp::from_u64(seed ^ 0xABCD);
    for (name, var) in sorted_vars(&vm) {
        let dims = var.dims().to_vec();
        let n: usize = dims.iter().product();
        let fan = if dims.len() == 2 { dims[1] } else { 4 };
        let b = 1.5 / (fan as f32).sqrt();
        let base = if dims.len() == 1 && name.ends_with("weight") { 1.0 } else { 0.0 };
        let v: Vec<f32> = (0..n).map(|_| base + u.uniform(-b, b)).collect();
        var.set(&Tensor::from_vec(v, dims, &dev)?)?;
    }
    Ok((vm, net))
}

/// The blob of a VarMap (`int8` or `f32`).
pub fn blob_of(arch: &Arch, vm: &VarMap, int8: bool) -> Result<Vec<u8>> {
    let (a, hp) = hparams(arch);
    build_blob(a, &hp, &varmap_tensors(vm)?, int8)
}

/// The candle forward pass on a core-shaped batch (B·len vectors, shared goal and τ).
pub fn candle_eval(arch: &Arch, net: &Net, z: &[Vec2], len: usize, goal: Vec2, tau: f32) -> Result<Vec<Vec2>> {
    let b = z.len() / len;
    let dev = Device::Cpu;
    let flat: Vec<f32> = z.iter().flat_map(|v| [v.x, v.y]).collect();
    let zt = Tensor::from_vec(flat, (b, len, 2), &dev)?;
    let cond = Cond::new(arch, &vec![[goal.x, goal.y]; b], &vec![tau; b], len, &dev)?;
    let out = net.forward(&zt, &cond)?.flatten_all()?.to_vec1::<f32>()?;
    Ok(out.chunks_exact(2).map(|c| Vec2::new(c[0], c[1])).collect())
}
