//! Helpers of the cross-crate tests in `tests/tests/`.

use flowmppi_core::{Error, Vec2, prior::VelocityField};

/// The exact conditional-OT velocity field of a Gaussian data distribution: data
/// `x1 ~ N(μ, s²I)` with `μ_t = mean` at every step, noise `x0 ~ N(0, I)`. For
/// `z = τ x1 + (1 − τ) x0`, `v(z, τ) = E[x1 − x0 | z] = μ + k(τ)(z − τμ)` with
/// `k = (τs² − (1 − τ)) / (τ²s² + (1 − τ)²)`. Smooth on [0, 1]; the goal is ignored.
///
/// A field whose flow is known in closed form, so sampler tests need no trained model.
#[derive(Debug, Clone, Copy)]
pub struct GaussianField {
    /// Mean scaled velocity at every step.
    pub mean: Vec2,
    /// Standard deviation of the data around the mean (scaled units).
    pub spread: f32,
    /// Longest sequence.
    pub max_len: usize,
}

impl VelocityField for GaussianField {
    fn max_len(&self) -> usize {
        self.max_len
    }
    fn scratch_len(&self, _len: usize) -> usize {
        0
    }
    fn eval_batch(
        &self,
        z: &[Vec2],
        len: usize,
        goal: Vec2,
        tau: f32,
        out: &mut [Vec2],
        _s: &mut [f32],
    ) -> Result<(), Error> {
        flowmppi_core::prior::check_args(z, len, self.max_len, goal, tau, out, 0, 0)?;
        let s2 = self.spread * self.spread;
        let k = (tau * s2 - (1.0 - tau)) / (tau * tau * s2 + (1.0 - tau) * (1.0 - tau));
        for (o, x) in out.iter_mut().zip(z) {
            *o = self.mean + (x - self.mean * tau) * k;
        }
        Ok(())
    }
}

/// [`GaussianField`]'s flow with the network predicting the end point
/// ([`flowmppi_core::prior::Objective::FlowEndpoint`]):
/// `E[x1 | z] = μ + τs²/(τ²s² + (1 − τ)²)·(z − τμ)`, whose velocity `(E[x1|z] − z)/(1 − τ)`
/// is `GaussianField`'s.
#[derive(Debug, Clone, Copy)]
pub struct GaussianEndpointField(pub GaussianField);

impl VelocityField for GaussianEndpointField {
    fn objective(&self) -> flowmppi_core::prior::Objective {
        flowmppi_core::prior::Objective::FlowEndpoint
    }
    fn max_len(&self) -> usize {
        self.0.max_len
    }
    fn scratch_len(&self, _len: usize) -> usize {
        0
    }
    fn eval_batch(
        &self,
        z: &[Vec2],
        len: usize,
        goal: Vec2,
        tau: f32,
        out: &mut [Vec2],
        _s: &mut [f32],
    ) -> Result<(), Error> {
        flowmppi_core::prior::check_args(z, len, self.0.max_len, goal, tau, out, 0, 0)?;
        let s2 = self.0.spread * self.0.spread;
        let k = tau * s2 / (tau * tau * s2 + (1.0 - tau) * (1.0 - tau));
        for (o, x) in out.iter_mut().zip(z) {
            *o = self.0.mean + (x - self.0.mean * tau) * k;
        }
        Ok(())
    }
}

/// The exact x0 prediction of a Gaussian data distribution under a diffusion schedule: data
/// `x0 ~ N(μ, s²I)`, `x_t = √ᾱ_t·x0 + √(1 − ᾱ_t)·ε`, so
/// `E[x0 | x_t] = μ + √ᾱ·s²/(ᾱ·s² + 1 − ᾱ)·(x_t − √ᾱ·μ)`. The network's time input
/// `τ = 1 − t/T` gives `t` back. A diffusion "model" known in closed form, for DDIM tests.
#[derive(Debug, Clone, Copy)]
pub struct GaussianDiffusion {
    /// Mean scaled velocity at every step.
    pub mean: Vec2,
    /// Standard deviation of the data around the mean (scaled units).
    pub spread: f32,
    /// Longest sequence.
    pub max_len: usize,
    /// The schedule it "was trained with".
    pub schedule: flowmppi_core::prior::DiffusionSchedule,
}

impl VelocityField for GaussianDiffusion {
    fn objective(&self) -> flowmppi_core::prior::Objective {
        flowmppi_core::prior::Objective::Diffusion(self.schedule)
    }
    fn max_len(&self) -> usize {
        self.max_len
    }
    fn scratch_len(&self, _len: usize) -> usize {
        0
    }
    fn eval_batch(
        &self,
        z: &[Vec2],
        len: usize,
        goal: Vec2,
        tau: f32,
        out: &mut [Vec2],
        _s: &mut [f32],
    ) -> Result<(), Error> {
        flowmppi_core::prior::check_args(z, len, self.max_len, goal, tau, out, 0, 0)?;
        let t = ((1.0 - tau) * self.schedule.steps as f32).round() as u32;
        let a = self.schedule.alpha_bar(t);
        let s2 = self.spread * self.spread;
        let k = a.sqrt() * s2 / (a * s2 + 1.0 - a);
        for (o, x) in out.iter_mut().zip(z) {
            *o = self.mean + (x - self.mean * a.sqrt()) * k;
        }
        Ok(())
    }
}

/// Runs `f` on a thread with a 256 MiB stack and waits for it (a panic in `f` fails the
/// caller): the paper-configuration CFM planners are large values that unoptimised test
/// builds move through the stack.
///
/// # Panics
/// When `f` panics, or the thread cannot be spawned.
pub fn on_big_stack(f: impl FnOnce() + Send + 'static) {
    std::thread::Builder::new().stack_size(256 << 20).spawn(f).unwrap().join().unwrap();
}
