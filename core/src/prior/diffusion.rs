//! The denoising-diffusion objective of the Diff-MPPI baselines (reference §7, the authors'
//! earlier CoBL-Diffusion): the noise schedule a diffusion blob was trained with, shared by
//! training (host) and DDIM sampling ([`crate::guidance::sampler`]) so that both see the same
//! bits.
//!
//! A diffusion model is the same network as a flow field (same blob, same
//! [`super::VelocityField::eval_batch`]); only what its output means differs:
//! - **flow** ([`Objective::Flow`]): `v_θ(z_τ, τ)` regresses the velocity `z1 − z0` at
//!   `z_τ = τ·z1 + (1 − τ)·z0`;
//! - **diffusion** ([`Objective::Diffusion`]): the network *predicts x0* (the clean scaled
//!   velocity sequence) from `x_t = √ᾱ_t·x0 + √(1 − ᾱ_t)·ε`, for integer `t ∈ 1..=T`. Its time
//!   input is `τ = 1 − t/T`, so that `τ = 1` is clean data as in the flow convention.
//!
//! The schedule is the cosine one of Nichol & Dhariwal: `ᾱ_t = f(t)/f(0)`,
//! `f(t) = cos²(((t/T) + s)/(1 + s) · π/2)`, `s = 0.008`, `T = 1000` in the reference. It is
//! computed in closed form (no per-step β clipped at 0.999: the two agree except in the last
//! steps before `T`, where `ᾱ ≈ 0` either way).
//!
//! A blob says which objective it was trained with through its hyper-parameters
//! ([`super::blob`]): an MLP blob with 4 is a flow field, with 5 (code 1) a flow field that
//! predicts its end point ([`Objective::FlowEndpoint`]), with 7 (code 2) a diffusion model
//! whose last two are `T` and `s` in millionths.

use crate::Vec2;

/// What a model's output means; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Objective {
    /// Conditional flow matching: the output is a velocity in flow time.
    Flow,
    /// Conditional flow matching with the network predicting the end point: the output is
    /// `ẑ1`, and the velocity is `(ẑ1 − z_τ)/(1 − τ)`. Trained by regressing `z1` at `z_τ`;
    /// the same flow, with the network's error no longer amplified by `1/(1 − τ)` in the
    /// one-jump estimate, so the samples come out smooth.
    FlowEndpoint,
    /// x0-predicting diffusion with this noise schedule.
    Diffusion(DiffusionSchedule),
}

/// Cosine noise schedule of an x0-predicting diffusion model; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffusionSchedule {
    /// Training noise levels `T` (1000 in the reference); `t` runs over `1..=T`.
    pub steps: u32,
    /// Offset `s` of the cosine schedule (0.008).
    pub cosine_s: f32,
}

impl Default for DiffusionSchedule {
    fn default() -> Self {
        Self::REFERENCE
    }
}

/// The coefficients of one DDIM step (η = 0) from noise level `t` to `t'`, with `a = ᾱ_t`
/// and `a' = ᾱ_{t'}`: what [`DdimStep::next`] needs, and the network's time input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DdimStep {
    /// The network's time input `τ = 1 − t/T`.
    pub tau: f32,
    /// `√a`.
    pub sa: f32,
    /// `1/√(1 − a)`.
    pub inv_sn: f32,
    /// `√a'`.
    pub sa1: f32,
    /// `√(1 − a')`.
    pub sn1: f32,
}

impl DdimStep {
    /// The same step ending on the clean sequence (`t' = 0`: `√a' = 1`, `√(1 − a') = 0`), for
    /// a schedule cut short.
    pub fn to_clean(self) -> Self {
        Self { sa1: 1.0, sn1: 0.0, ..self }
    }

    /// One coordinate pair of `x_{t'} = √a'·target + √(1 − a')·ε̂`, with the noise estimate
    /// `ε̂ = (x_t − √a·x0)/√(1 − a)` from the network's prediction `x0`; `target` is `x0`
    /// itself, or `x0` changed by guidance or inpainting.
    #[inline(always)]
    pub fn next(&self, x_t: Vec2, x0: Vec2, target: Vec2) -> Vec2 {
        let eps = (x_t - x0 * self.sa) * self.inv_sn;
        target * self.sa1 + eps * self.sn1
    }
}

/// Most training noise levels a blob may declare.
pub const MAX_DIFFUSION_STEPS: u32 = 100_000;

impl DiffusionSchedule {
    /// The reference: `T = 1000`, `s = 0.008`.
    pub const REFERENCE: Self = Self { steps: 1000, cosine_s: 0.008 };

    /// The schedule from a blob's hyper-parameters `T` and `s`·10⁶; `None` when `T` is 0 or
    /// above [`MAX_DIFFUSION_STEPS`], or `s` is 0 or at least 1.
    pub fn from_hparams(steps: u32, s_micro: u32) -> Option<Self> {
        if steps == 0 || steps > MAX_DIFFUSION_STEPS || s_micro == 0 || s_micro >= 1_000_000 {
            return None;
        }
        Some(Self { steps, cosine_s: s_micro as f32 * 1e-6 })
    }

    /// The schedule a training configuration asks for, with `s` rounded to the millionths a
    /// blob stores (so that training and sampling use the same `s`); `None` as
    /// [`DiffusionSchedule::from_hparams`], or for a non-finite `s`.
    pub fn quantized(steps: u32, cosine_s: f32) -> Option<Self> {
        let micro = libm::roundf(cosine_s * 1e6);
        if !(micro.is_finite() && micro >= 0.0 && micro < u32::MAX as f32) {
            return None;
        }
        Self::from_hparams(steps, micro as u32)
    }

    /// `s`·10⁶, rounded: what a blob stores.
    pub fn s_micro(&self) -> u32 {
        libm::roundf(self.cosine_s * 1e6) as u32
    }

    /// `ᾱ_t` for `t ∈ 0..=T` (1 at `t = 0`, ≈ 0 at `T`); `t` above `T` counts as `T`.
    pub fn alpha_bar(&self, t: u32) -> f32 {
        let f = |x: f32| {
            let c = libm::cosf((x + self.cosine_s) / (1.0 + self.cosine_s) * core::f32::consts::FRAC_PI_2);
            c * c
        };
        let x = t.min(self.steps) as f32 / self.steps as f32;
        (f(x) / f(0.0)).clamp(0.0, 1.0)
    }

    /// The network's time input at noise level `t`: `τ = 1 − t/T`.
    pub fn flow_time(&self, t: u32) -> f32 {
        1.0 - t.min(self.steps) as f32 / self.steps as f32
    }

    /// DDIM step `i` of `n` ([`DiffusionSchedule::ddim_level`] to the next level).
    pub fn ddim_step(&self, i: usize, n: usize) -> DdimStep {
        let (t, t1) = (self.ddim_level(i, n), self.ddim_level(i + 1, n));
        let (a, a1) = (self.alpha_bar(t), self.alpha_bar(t1));
        DdimStep {
            tau: self.flow_time(t),
            sa: libm::sqrtf(a),
            inv_sn: 1.0 / libm::sqrtf(1.0 - a),
            sa1: libm::sqrtf(a1),
            sn1: libm::sqrtf(1.0 - a1),
        }
    }

    /// Noise level of DDIM step `i` of `n` (`i = 0` the noisiest, `t = T`; `i = n` is `t = 0`,
    /// clean): `t_i = ⌊T·(n − i)/n⌋`, so 50 steps of `T = 1000` visit 1000, 980, …, 20.
    pub fn ddim_level(&self, i: usize, n: usize) -> u32 {
        if n == 0 || i >= n {
            return 0;
        }
        ((self.steps as u64 * (n - i) as u64) / n as u64) as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_schedule_runs_from_one_to_zero_and_decreases() {
        let s = DiffusionSchedule::REFERENCE;
        assert_eq!(s.alpha_bar(0), 1.0);
        assert!(s.alpha_bar(1000) < 1e-6);
        let mut last = 1.0;
        for t in 1..=1000 {
            let a = s.alpha_bar(t);
            assert!(a <= last, "ᾱ must not increase ({t})");
            last = a;
        }
        // Nichol & Dhariwal's cosine schedule at the midpoint: cos²((0.5+s)/(1+s)·π/2)/f(0).
        assert!((s.alpha_bar(500) - 0.4936).abs() < 1e-3, "{}", s.alpha_bar(500));
    }

    #[test]
    fn ddim_levels_and_flow_time() {
        let s = DiffusionSchedule::REFERENCE;
        assert_eq!(s.ddim_level(0, 50), 1000);
        assert_eq!(s.ddim_level(1, 50), 980);
        assert_eq!(s.ddim_level(49, 50), 20);
        assert_eq!(s.ddim_level(50, 50), 0);
        assert_eq!(s.ddim_level(0, 0), 0);
        assert_eq!(s.flow_time(1000), 0.0);
        assert_eq!(s.flow_time(0), 1.0);
    }

    #[test]
    fn hparams_round_trip_and_reject_out_of_range() {
        let s = DiffusionSchedule::REFERENCE;
        assert_eq!(DiffusionSchedule::from_hparams(s.steps, s.s_micro()), Some(s));
        assert_eq!(DiffusionSchedule::from_hparams(0, 8000), None);
        assert_eq!(DiffusionSchedule::from_hparams(1000, 0), None);
        assert_eq!(DiffusionSchedule::from_hparams(1000, 1_000_000), None);
        assert_eq!(DiffusionSchedule::from_hparams(MAX_DIFFUSION_STEPS + 1, 8000), None);
        // A configuration's s is rounded to what the blob stores.
        assert_eq!(DiffusionSchedule::quantized(1000, 0.008), Some(s));
        assert_eq!(DiffusionSchedule::quantized(1000, 0.008_000_4), Some(s));
        for bad in [f32::NAN, f32::INFINITY, -0.5, 0.0, 1.0, 3.0] {
            assert_eq!(DiffusionSchedule::quantized(1000, bad), None, "{bad}");
        }
    }

    #[test]
    fn a_ddim_step_mixes_like_the_formula_and_a_clean_one_ends_on_its_target() {
        let s = DiffusionSchedule::REFERENCE;
        let step = s.ddim_step(40, 50);
        let (a, a1) = (s.alpha_bar(200), s.alpha_bar(180));
        assert_eq!(step.tau, 0.8);
        let (x, x0, g) = (Vec2::new(0.3, -0.2), Vec2::new(0.1, 0.0), Vec2::new(0.12, 0.01));
        let eps = (x - x0 * libm::sqrtf(a)) / libm::sqrtf(1.0 - a);
        let want = g * libm::sqrtf(a1) + eps * libm::sqrtf(1.0 - a1);
        assert!((step.next(x, x0, g) - want).norm() < 1e-6);
        assert_eq!(step.to_clean().next(x, x0, g), g);
    }
}
