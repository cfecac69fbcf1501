//! Checkpoints: weights, optimiser moments and run state, written atomically; and loading.

use super::config::Arch;
use super::ema::Ema;
use super::model::Net;
use super::optim::AdamW;
use crate::output::write_atomic_via;
use anyhow::{Context, Result};
use candle_core::{DType, Device};
use candle_nn::{VarBuilder, VarMap};
use std::path::{Path, PathBuf};

/// Checkpoint file paths in a run directory.
pub struct CkptPaths {
    /// Weights (safetensors, VarMap names).
    pub weights: PathBuf,
    /// Optimiser moments.
    pub optim: PathBuf,
    /// Step and loss history (TOML).
    pub state: PathBuf,
    /// The moving average of the weights (`train.ema_decay > 0`), the weights' names.
    pub ema: PathBuf,
}

impl CkptPaths {
    /// Paths under `dir`.
    pub fn new(dir: &Path) -> Self {
        Self {
            weights: dir.join("model.safetensors"),
            optim: dir.join("optim.safetensors"),
            state: dir.join("state.toml"),
            ema: dir.join(super::ema::EMA_FILE),
        }
    }
}

/// What a run has done so far (the `state.toml` of a checkpoint).
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct RunState {
    /// Optimiser steps done.
    pub step: u64,
    /// Seconds of training so far (all sessions).
    pub seconds: f64,
    /// (step, mean training loss since the previous record, validation loss).
    pub history: Vec<(u64, f32, f32)>,
    /// Windows in the training / validation splits.
    pub n_train: usize,
    /// Windows in the validation split.
    pub n_val: usize,
    /// Config name.
    pub name: String,
    /// Best validation loss so far and its step (its weights are `best.safetensors`).
    pub best: Option<(u64, f32)>,
    /// (step, validation loss of the moving average), when `train.ema_decay > 0`.
    #[serde(default)]
    pub ema_history: Vec<(u64, f32)>,
}

/// Writes a checkpoint atomically, file by file (weights, moments and the moving average
/// first, the state last, so a state file never points at newer weights than exist).
pub fn save_checkpoint(dir: &Path, vm: &VarMap, opt: &AdamW, ema: Option<&Ema>, st: &RunState) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    let p = CkptPaths::new(dir);
    write_atomic_via(&p.weights, |t| Ok(vm.save(t)?))?;
    write_atomic_via(&p.optim, |t| Ok(candle_core::safetensors::save(&opt.tensors(), t)?))?;
    if let Some(e) = ema {
        write_atomic_via(&p.ema, |t| e.save(t))?;
    }
    write_atomic_via(&p.state, |t| Ok(std::fs::write(t, toml::to_string(st)?)?))?;
    Ok(())
}

/// Loads the weights of a checkpoint into a network of `arch`.
pub fn load_net(arch: &Arch, weights: &Path, dev: &Device) -> Result<(VarMap, Net)> {
    let mut vm = VarMap::new();
    let vb = VarBuilder::from_varmap(&vm, DType::F32, dev);
    let net = Net::new(arch, vb)?;
    vm.load(weights).with_context(|| format!("loading {}", weights.display()))?;
    Ok((vm, net))
}
