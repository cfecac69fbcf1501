//! Trained CFM velocity-field weights shipped with flowmppi.
//!
//! Each model is a byte blob in the format that `flowmppi export` writes and that
//! `flowmppi_core::prior::Field::from_blob` loads (layout: `flowmppi_core::prior::blob`);
//! the model cards next to the blobs (`models/<name>.md`) say how each was made, how big and
//! fast each is, and how well it samples.
//!
//! - `mlp-h128`: the planner's model. 90 k parameters, 74 k multiply-adds per evaluation at
//!   L = 80, 96 KiB as int8. Trained on ETH (eth + hotel).
//! - `mlp-h128-ddpm`: the same MLP trained as an x0-predicting diffusion model (T = 1000,
//!   cosine schedule): the prior of the Diff-MPPI baselines, sampled by DDIM.
//! - `mlp-h128-endpoint`: the same MLP trained by flow matching with the network regressing
//!   the flow's end point `z1` instead of its velocity: ten times smoother samples.
//! - `mlp-h128-ema`: `mlp-h128` trained twice as long (160,000 steps) with a moving average
//!   of its weights: a third less goal error unguided, but no better in closed loop
//!   (`results/2026-12-20-prior-ema/`), so not the default; `--model models/mlp-h128-ema.f32.fmb`.
//! - `tf-d32`: a small transformer (d = 32, 2 layers, 2 heads) for comparison. 23 k
//!   parameters but 2.2 M multiply-adds per evaluation at L = 80 (attention over 82 tokens).
#![no_std]

/// `mlp-h128`, int8 weights with per-channel scales (the microcontroller's model).
pub static MLP_H128_INT8: &[u8] = include_bytes!("../mlp-h128.fmb");
/// `mlp-h128`, f32 weights.
pub static MLP_H128_F32: &[u8] = include_bytes!("../mlp-h128.f32.fmb");
/// `mlp-h128-ema` (`mlp-h128` trained 160,000 steps, its moving average), int8 weights.
pub static MLP_H128_EMA_INT8: &[u8] = include_bytes!("../mlp-h128-ema.fmb");
/// `mlp-h128-ema`, f32 weights.
pub static MLP_H128_EMA_F32: &[u8] = include_bytes!("../mlp-h128-ema.f32.fmb");
/// `tf-d32`, int8 weights with per-channel scales.
pub static TF_D32_INT8: &[u8] = include_bytes!("../tf-d32.fmb");
/// `tf-d32`, f32 weights.
pub static TF_D32_F32: &[u8] = include_bytes!("../tf-d32.f32.fmb");

/// `mlp-h128-ddpm` (the Diff-MPPI baselines' diffusion prior), int8 weights.
pub static MLP_H128_DDPM_INT8: &[u8] = include_bytes!("../mlp-h128-ddpm.fmb");
/// `mlp-h128-ddpm`, f32 weights.
pub static MLP_H128_DDPM_F32: &[u8] = include_bytes!("../mlp-h128-ddpm.f32.fmb");

/// `mlp-h128-endpoint` (the flow model regressing its end point), int8 weights.
pub static MLP_H128_ENDPOINT_INT8: &[u8] = include_bytes!("../mlp-h128-endpoint.fmb");
/// `mlp-h128-endpoint`, f32 weights.
pub static MLP_H128_ENDPOINT_F32: &[u8] = include_bytes!("../mlp-h128-endpoint.f32.fmb");

/// Every shipped model: (name, int8 blob, f32 blob).
pub static ALL: &[(&str, &[u8], &[u8])] = &[
    ("mlp-h128", MLP_H128_INT8, MLP_H128_F32),
    ("mlp-h128-ema", MLP_H128_EMA_INT8, MLP_H128_EMA_F32),
    ("tf-d32", TF_D32_INT8, TF_D32_F32),
    ("mlp-h128-ddpm", MLP_H128_DDPM_INT8, MLP_H128_DDPM_F32),
    ("mlp-h128-endpoint", MLP_H128_ENDPOINT_INT8, MLP_H128_ENDPOINT_F32),
];

/// The planner's default model: `mlp-h128` with f32 weights. The host (`flowmppi`, without
/// `--model`) plans with it, and every committed result table was made with it.
pub fn default_model() -> &'static [u8] {
    MLP_H128_F32
}

/// The same model quantized to int8 (per output channel), for flash-limited targets: the
/// firmware embeds it. At 300 crowd scenarios it plans within the intervals of the f32 one
/// (`results/2026-12-16-300/int8/`).
pub fn mcu_model() -> &'static [u8] {
    MLP_H128_INT8
}

/// The diffusion baselines' model: `mlp-h128-ddpm` with f32 weights, the `mlp-h128` network
/// trained as an x0-predicting diffusion model (T = 1000, cosine schedule) on the same data.
pub fn diffusion_model() -> &'static [u8] {
    MLP_H128_DDPM_F32
}

/// The same diffusion model quantized to int8.
pub fn diffusion_mcu_model() -> &'static [u8] {
    MLP_H128_DDPM_INT8
}

/// A shipped blob by name (`mlp-h128`, `tf-d32`) and precision.
pub fn by_name(name: &str, int8: bool) -> Option<&'static [u8]> {
    ALL.iter().find(|m| m.0 == name).map(|m| if int8 { m.1 } else { m.2 })
}
