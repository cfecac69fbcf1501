//! The optimiser and its learning-rate schedule.

use anyhow::{Context, Result};
use candle_core::{Tensor, Var};
use candle_nn::VarMap;
use std::collections::HashMap;

use super::trainer::sorted_vars;

/// AdamW with decoupled weight decay (β = 0.9, 0.999, ε = 1e-8), moments checkpointable.
pub struct AdamW {
    vars: Vec<(String, Var)>,
    m: Vec<Tensor>,
    v: Vec<Tensor>,
    /// Steps taken.
    pub t: u64,
    wd: f64,
}

impl AdamW {
    /// Zero moments for every variable of `vm`.
    pub fn new(vm: &VarMap, wd: f64) -> Result<Self> {
        let vars = sorted_vars(vm);
        let m = vars.iter().map(|(_, v)| v.zeros_like()).collect::<candle_core::Result<Vec<_>>>()?;
        let v = m.clone();
        Ok(Self { vars, m, v, t: 0, wd })
    }

    /// One step at learning rate `lr` on the gradients of `loss`.
    pub fn step(&mut self, loss: &Tensor, lr: f64) -> Result<()> {
        let grads = loss.backward()?;
        self.t += 1;
        let (b1, b2, eps) = (0.9f64, 0.999f64, 1e-8f64);
        let c1 = 1.0 - b1.powi(self.t as i32);
        let c2 = 1.0 - b2.powi(self.t as i32);
        for (i, (_, var)) in self.vars.iter().enumerate() {
            let Some(g) = grads.get(var) else { continue };
            let m = ((&self.m[i] * b1)? + (g * (1.0 - b1))?)?;
            let v = ((&self.v[i] * b2)? + (g.sqr()? * (1.0 - b2))?)?;
            let upd = ((&m / c1)? / ((&v / c2)?.sqrt()? + eps)?)?;
            let w = var.as_tensor();
            let nw = ((w * (1.0 - lr * self.wd))? - (upd * lr)?)?;
            var.set(&nw)?;
            self.m[i] = m;
            self.v[i] = v;
        }
        Ok(())
    }

    pub(crate) fn tensors(&self) -> HashMap<String, Tensor> {
        let mut h = HashMap::new();
        for (i, (n, _)) in self.vars.iter().enumerate() {
            h.insert(format!("m.{n}"), self.m[i].clone());
            h.insert(format!("v.{n}"), self.v[i].clone());
        }
        h
    }

    pub(crate) fn load(&mut self, h: &HashMap<String, Tensor>, t: u64) -> Result<()> {
        for (i, (n, _)) in self.vars.iter().enumerate() {
            self.m[i] = h.get(&format!("m.{n}")).with_context(|| format!("optimiser state lacks m.{n}"))?.clone();
            self.v[i] = h.get(&format!("v.{n}")).with_context(|| format!("optimiser state lacks v.{n}"))?.clone();
        }
        self.t = t;
        Ok(())
    }
}

/// Learning rate at `step` (0-based): linear warm-up, then cosine from `lr` to `lr_final`.
pub fn lr_at(c: &super::config::TrainConfig, step: u64) -> f64 {
    if step < c.warmup {
        return c.lr * (step + 1) as f64 / c.warmup as f64;
    }
    let span = c.steps.saturating_sub(c.warmup).max(1) as f64;
    let x = ((step - c.warmup) as f64 / span).min(1.0);
    c.lr_final + 0.5 * (c.lr - c.lr_final) * (1.0 + (std::f64::consts::PI * x).cos())
}
