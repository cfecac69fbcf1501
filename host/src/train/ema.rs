//! An exponential moving average of the weights (`train.ema_decay`), kept beside the trained
//! weights and checkpointed as `ema.safetensors` with the same variable names, so that
//! `flowmppi export --checkpoint runs/<name>/ema.safetensors` exports it like any checkpoint.
//!
//! After optimiser step `t` (1-based) every averaged tensor becomes
//! `a ← d_t·a + (1 − d_t)·w` with `d_t = min(decay, (1 + t)/(10 + t))`: the usual warm-up, so
//! that the average does not remember the initial weights for `1/(1 − decay)` steps. The
//! average never feeds back into training: the trained weights, and so a run's loss bits, are
//! the same with or without it.

use super::trainer::sorted_vars;
use anyhow::{Context, Result};
use candle_core::{Device, Tensor, Var};
use candle_nn::VarMap;
use std::collections::HashMap;
use std::path::Path;

/// File name of the averaged weights in a run directory.
pub const EMA_FILE: &str = "ema.safetensors";

/// The moving average of every variable of a [`VarMap`], in [`sorted_vars`] order.
pub struct Ema {
    vars: Vec<(String, Var)>,
    avg: Vec<Tensor>,
    decay: f64,
}

/// The decay used after optimiser step `t` (1-based): `min(decay, (1 + t)/(10 + t))`.
pub fn decay_at(decay: f64, t: u64) -> f64 {
    decay.min((1.0 + t as f64) / (10.0 + t as f64))
}

impl Ema {
    /// An average that starts at the current weights of `vm`.
    pub fn new(vm: &VarMap, decay: f64) -> Result<Self> {
        let vars = sorted_vars(vm);
        let avg = snapshot(&vars)?;
        Ok(Self { vars, avg, decay })
    }

    /// An average read from `path` (a resumed run), for the variables of `vm`.
    pub fn load(vm: &VarMap, decay: f64, path: &Path, dev: &Device) -> Result<Self> {
        let h = candle_core::safetensors::load(path, dev).with_context(|| format!("loading {}", path.display()))?;
        let vars = sorted_vars(vm);
        let avg = vars
            .iter()
            .map(|(n, _)| h.get(n).cloned().with_context(|| format!("{} lacks {n}", path.display())))
            .collect::<Result<Vec<_>>>()?;
        Ok(Self { vars, avg, decay })
    }

    /// Folds the current weights in, after optimiser step `t` (1-based).
    pub fn update(&mut self, t: u64) -> Result<()> {
        let d = decay_at(self.decay, t);
        for (a, (_, var)) in self.avg.iter_mut().zip(&self.vars) {
            // Detached: an expression of a variable records its operands for backprop, and
            // a chain of averages that remembers every step's operands grows by megabytes
            // per step.
            *a = ((&*a * d)? + (var.as_tensor().detach() * (1.0 - d))?)?.detach();
        }
        Ok(())
    }

    /// The averaged tensors by variable name (what [`Self::save`] writes).
    pub fn tensors(&self) -> HashMap<String, Tensor> {
        self.vars.iter().zip(&self.avg).map(|((n, _), a)| (n.clone(), a.clone())).collect()
    }

    /// Writes the average to `path` (safetensors, the VarMap's names).
    pub fn save(&self, path: &Path) -> Result<()> {
        Ok(candle_core::safetensors::save(&self.tensors(), path)?)
    }

    /// Runs `f` with the averaged weights in the variables, then puts the trained ones back
    /// (also when `f` fails).
    pub fn with_averaged<T>(&self, f: impl FnOnce() -> Result<T>) -> Result<T> {
        let trained = snapshot(&self.vars)?;
        for ((_, v), a) in self.vars.iter().zip(&self.avg) {
            v.set(a)?;
        }
        let out = f();
        for ((_, v), w) in self.vars.iter().zip(&trained) {
            v.set(w)?;
        }
        out
    }
}

/// Detached copies of the current values of `vars`.
fn snapshot(vars: &[(String, Var)]) -> Result<Vec<Tensor>> {
    Ok(vars.iter().map(|(_, v)| Ok(v.as_tensor().copy()?.detach())).collect::<candle_core::Result<Vec<_>>>()?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::DType;

    #[test]
    fn the_decay_warms_up_to_its_setting() {
        assert!((decay_at(0.999, 1) - 2.0 / 11.0).abs() < 1e-12);
        assert_eq!(decay_at(0.999, 1_000_000), 0.999);
        assert_eq!(decay_at(0.0, 5), 0.0);
    }

    #[test]
    fn the_average_follows_the_weights_and_with_averaged_restores_them() {
        let dev = Device::Cpu;
        let vm = VarMap::new();
        let w = vm.get(2, "w", candle_nn::Init::Const(1.0), DType::F32, &dev).unwrap();
        let mut e = Ema::new(&vm, 0.5).unwrap();
        let var = &sorted_vars(&vm)[0].1;
        var.set(&Tensor::new(&[3.0f32, 5.0], &dev).unwrap()).unwrap();
        // t = 1: d = min(0.5, 2/11) = 2/11.
        e.update(1).unwrap();
        let a = e.tensors()["w"].to_vec1::<f32>().unwrap();
        let d = 2.0f32 / 11.0;
        assert!((a[0] - (d + (1.0 - d) * 3.0)).abs() < 1e-6 && (a[1] - (d + (1.0 - d) * 5.0)).abs() < 1e-6);
        assert!(e.tensors().values().all(|t| !t.track_op()), "the average must not record a graph");
        let seen = e.with_averaged(|| Ok(var.as_tensor().to_vec1::<f32>()?)).unwrap();
        assert_eq!(seen, a);
        assert_eq!(w.to_vec1::<f32>().unwrap(), vec![3.0, 5.0], "trained weights back after with_averaged");
    }
}
