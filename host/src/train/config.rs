//! The model/training configuration file (`models/<name>.toml`).
//!
//! ```toml
//! name = "mlp-h128"
//! arch = "mlp"            # or "transformer"
//! seed = 1
//! objective = "flow"      # or "flow-endpoint" (MLP only: regress z1, not z1 − z0),
//!                         # or "ddpm-x0" (x0-predicting diffusion, MLP only)
//! [diffusion]             # only for objective = "ddpm-x0"; these are the defaults
//! steps = 1000            # training noise levels T
//! cosine_s = 0.008        # offset of the cosine schedule
//! [mlp]                   # only for arch = "mlp"
//! hidden = 128
//! layers = 3
//! n_freq = 8
//! [transformer]           # only for arch = "transformer"
//! d_model = 32
//! layers = 2
//! heads = 2
//! d_ff = 64
//! n_freq = 8
//! d_time = 64
//! [train]
//! steps = 20000
//! batch = 256
//! lr = 1e-3               # peak; cosine decay to lr_final over `steps`
//! lr_final = 1e-4
//! warmup = 200
//! weight_decay = 0.0
//! val_every = 1000
//! checkpoint_every = 2000
//! ```

use anyhow::{Context, Result, bail};
use flowmppi_core::prior::{DiffusionSchedule, Objective};
use serde::Deserialize;
use std::path::Path;

/// Longest sequence every model is built for (the reference horizon).
pub const MAX_LEN: usize = flowmppi_core::HORIZON;
/// Shortest training length (the reference draws L from 10..=80).
pub const MIN_LEN: usize = 10;

/// The whole configuration.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Model name (file stem of the blob and the model card).
    pub name: String,
    /// `"mlp"` or `"transformer"`.
    pub arch: String,
    /// Seed of initialisation, batches, noise and flow times.
    #[serde(default = "one")]
    pub seed: u64,
    /// Training objective: `"flow"` (conditional flow matching, the network regresses the
    /// velocity `z1 − z0`; the default), `"flow-endpoint"` (the same flow, the network
    /// regresses the end point `z1`) or `"ddpm-x0"` (x0-predicting diffusion with the cosine
    /// schedule of `[diffusion]`; the Diff-MPPI baselines' prior, reference §7).
    #[serde(default = "flow")]
    pub objective: String,
    /// The diffusion schedule (`objective = "ddpm-x0"`).
    pub diffusion: Option<DiffusionConfig>,
    /// MLP sizes.
    pub mlp: Option<MlpConfig>,
    /// Transformer sizes.
    pub transformer: Option<TransformerConfig>,
    /// Optimisation.
    pub train: TrainConfig,
}

fn one() -> u64 {
    1
}
fn flow() -> String {
    "flow".into()
}

/// The noise schedule of a diffusion model (`flowmppi_core::prior::diffusion`).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiffusionConfig {
    /// Training noise levels `T` (reference 1000).
    #[serde(default = "d_diff_steps")]
    pub steps: u32,
    /// Offset `s` of the cosine schedule (reference 0.008).
    #[serde(default = "d_cosine_s")]
    pub cosine_s: f32,
}

fn d_diff_steps() -> u32 {
    1000
}
fn d_cosine_s() -> f32 {
    0.008
}

/// Sizes of the MLP.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MlpConfig {
    /// Hidden width.
    pub hidden: usize,
    /// Hidden layers.
    pub layers: usize,
    /// Flow-time frequencies.
    pub n_freq: usize,
}

/// Sizes of the transformer.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransformerConfig {
    /// Token width.
    pub d_model: usize,
    /// Encoder layers.
    pub layers: usize,
    /// Attention heads.
    pub heads: usize,
    /// Feed-forward width.
    pub d_ff: usize,
    /// Flow-time frequencies.
    pub n_freq: usize,
    /// Hidden width of the flow-time MLP.
    pub d_time: usize,
}

/// Optimisation settings.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainConfig {
    /// Optimiser steps.
    pub steps: u64,
    /// Batch size.
    #[serde(default = "d_batch")]
    pub batch: usize,
    /// Peak learning rate (AdamW).
    #[serde(default = "d_lr")]
    pub lr: f64,
    /// Final learning rate of the cosine decay.
    #[serde(default = "d_lr_final")]
    pub lr_final: f64,
    /// Linear warm-up steps.
    #[serde(default = "d_warmup")]
    pub warmup: u64,
    /// Decoupled weight decay.
    #[serde(default)]
    pub weight_decay: f64,
    /// Validation every this many steps.
    #[serde(default = "d_val")]
    pub val_every: u64,
    /// Checkpoint every this many steps.
    #[serde(default = "d_ckpt")]
    pub checkpoint_every: u64,
    /// Decay of an exponential moving average of the weights, per optimiser step
    /// ([`super::ema`]); 0 (the default, and every shipped model before `mlp-h128-ema`) keeps
    /// none. The average is validated beside the trained weights and written as
    /// `ema.safetensors`; it never changes the training itself.
    #[serde(default)]
    pub ema_decay: f64,
}

fn d_batch() -> usize {
    256
}
fn d_lr() -> f64 {
    1e-3
}
fn d_lr_final() -> f64 {
    1e-4
}
fn d_warmup() -> u64 {
    200
}
fn d_val() -> u64 {
    1000
}
fn d_ckpt() -> u64 {
    2000
}

/// The architecture with its sizes.
#[derive(Debug, Clone, Copy)]
pub enum Arch {
    /// See [`MlpConfig`].
    Mlp(MlpConfig),
    /// See [`TransformerConfig`].
    Transformer(TransformerConfig),
}

impl Config {
    /// Reads and checks a config file.
    pub fn load(path: &Path) -> Result<Self> {
        let s = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let c: Config = toml::from_str(&s).with_context(|| format!("parsing {}", path.display()))?;
        c.arch()?;
        c.objective().with_context(|| format!("in {}", path.display()))?;
        c.check_train().with_context(|| format!("in {}", path.display()))?;
        Ok(c)
    }

    /// Parses and checks a config from TOML text.
    pub fn parse(s: &str) -> Result<Self> {
        let c: Config = toml::from_str(s)?;
        c.arch()?;
        c.objective()?;
        c.check_train()?;
        Ok(c)
    }

    /// Checks the `[train]` values that serde cannot.
    pub fn check_train(&self) -> Result<()> {
        let d = self.train.ema_decay;
        if !(d.is_finite() && (0.0..1.0).contains(&d)) {
            bail!("train.ema_decay: must be at least 0 and below 1 (0 = no average), got {d}");
        }
        Ok(())
    }

    /// The training objective that `objective` (and `[diffusion]`) name.
    pub fn objective(&self) -> Result<Objective> {
        match (self.objective.as_str(), self.diffusion) {
            ("flow", None) => Ok(Objective::Flow),
            ("flow-endpoint", None) => {
                if !matches!(self.arch.as_str(), "mlp") {
                    bail!("objective = \"flow-endpoint\" needs arch = \"mlp\" (the blob format tags the MLP only)");
                }
                Ok(Objective::FlowEndpoint)
            }
            ("flow" | "flow-endpoint", Some(_)) => bail!("[diffusion] needs objective = \"ddpm-x0\""),
            ("ddpm-x0", d) => {
                if !matches!(self.arch.as_str(), "mlp") {
                    bail!("objective = \"ddpm-x0\" needs arch = \"mlp\" (the blob format tags the MLP only)");
                }
                let d = d.unwrap_or(DiffusionConfig { steps: d_diff_steps(), cosine_s: d_cosine_s() });
                match DiffusionSchedule::quantized(d.steps, d.cosine_s) {
                    Some(s) => Ok(Objective::Diffusion(s)),
                    None => bail!(
                        "diffusion.steps must be in 1..={} and diffusion.cosine_s in (0, 1), got {} and {}",
                        flowmppi_core::prior::diffusion::MAX_DIFFUSION_STEPS,
                        d.steps,
                        d.cosine_s
                    ),
                }
            }
            (o, _) => bail!("objective {o:?} is not \"flow\", \"flow-endpoint\" or \"ddpm-x0\""),
        }
    }

    /// The architecture section that `arch` names.
    pub fn arch(&self) -> Result<Arch> {
        match (self.arch.as_str(), self.mlp, self.transformer) {
            ("mlp", Some(m), _) => {
                if m.hidden == 0 || m.layers == 0 || m.layers > flowmppi_core::prior::MAX_LAYERS || m.n_freq == 0 {
                    bail!("mlp sizes out of range");
                }
                Ok(Arch::Mlp(m))
            }
            ("transformer", _, Some(t)) => {
                if t.d_model % t.heads != 0 || t.d_model % 2 != 0 || t.layers > flowmppi_core::prior::MAX_LAYERS {
                    bail!("d_model must be even and divisible by heads; at most 8 layers");
                }
                Ok(Arch::Transformer(t))
            }
            (a, _, _) => bail!("arch {a:?} needs its [{a}] section (mlp or transformer)"),
        }
    }

    /// Architecture tag and hyper-parameters in blob order.
    pub fn blob_hparams(&self) -> Result<(u8, Vec<u32>)> {
        use flowmppi_core::prior::blob;
        Ok(match self.arch()? {
            Arch::Mlp(m) => {
                let mut hp = vec![MAX_LEN as u32, m.hidden as u32, m.layers as u32, m.n_freq as u32];
                hp.extend(flowmppi_core::prior::blob::objective_hparams(self.objective()?));
                (blob::ARCH_MLP, hp)
            }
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
        })
    }
}
