//! Reward-guided CFM sampling: Algorithm 1 as the reference implements it, with warm start.
//!
//! All sequences here are **scaled single-integrator velocity sequences in the model frame**
//! (see [`crate::guidance::reward`]): a sequence of length `L` starts with the `n_h` most recent
//! executed velocities (the inpainted history) followed by `L − n_h` planned ones, and its
//! positions are measured from where the robot was `n_h` steps ago.
//!
//! One flow step from `τ_i` to `τ_{i+1}` (reference §3):
//! 1. inpaint the history into the first `n_h` slots of `z`;
//! 2. `v = v_θ(z, goal, τ_i)` for the whole batch;
//! 3. one-jump estimate `ẑ1 = z + (1 − τ_i)·v`, history re-inpainted;
//! 4. gradients of the CBF and goal rewards with respect to `ẑ1` (not through the network),
//!    history slots zeroed;
//! 5. each gradient rescaled to the size of `v`, `ĝ = g·‖v‖/(‖g‖ + 1e-8)`, both norms over
//!    the whole batch ([`GradRescale::BatchNorm`]);
//! 6. `ṽ = v + w_goal·ĝ_goal + w_safe[b]·m_t·ĝ_cbf` with the markup `m_t = μ^(L−1−t)`;
//! 7. `z ← z + (τ_{i+1} − τ_i)·ṽ`.
//!
//! Two options depart from the reference: rewards on the current `z` instead of `ẑ1`
//! ([`SamplerConfig::flow_reward`]), and guidance in the last `k` steps only
//! ([`SamplerConfig::flow_guided_steps`]; the others are step 7 with `ṽ = v`, except a step
//! that a budget cuts, which is always guided).
//!
//! Samples are split into equal blocks, block `b` guided with `w_safe[b]` (the last block
//! takes any remainder). Cold start: `z ~ N(0, I)` over the cold schedule. Warm start from a
//! previous sequence `u`: `z = τ_0·u + (1 − τ_0)·ε` over the warm schedule starting at `τ_0`
//! (0.8 in the reference, so `z = 0.8·u + 0.2·ε`).
//!
//! Draw order (determinism): sample by sample, step by step, x before y.
//!
//! ## DDIM (the Diff-MPPI baselines, reference §7)
//! With [`Generator::Ddim`] and an x0-predicting diffusion model
//! ([`crate::prior::diffusion`]) the same loop denoises instead of integrating: `n` DDIM
//! steps (η = 0) over the noise levels `t_i = ⌊T·(n − i)/n⌋`, from `x = ε ~ N(0, I)`. One
//! step from `t` to `t'` (`a = ᾱ_t`, `a' = ᾱ_{t'}`):
//! 1. `x̂0 = f_θ(x_t, goal, τ = 1 − t/T)`;
//! 2. only in the last `guided_steps` steps: the CBF and goal gradients, taken on the noisy
//!    `x_t` ([`RewardOn::Noisy`], the reference: "diffusion evaluates reward gradients on
//!    noisy trajectories") or on `x̂0` ([`RewardOn::Predicted`]), history inpainted and
//!    zeroed as above, rescaled to the size of `x̂0 − x_t` (the displacement still to go, the
//!    counterpart of the flow's `(1 − τ)·v`), weighted and marked up as in steps 5–6, and
//!    added to `x̂0`;
//! 3. `ε̂ = (x_t − √a·x̂0)/√(1 − a)` (from the unguided `x̂0`), the history inpainted into the
//!    guided `x̃0`, and `x_{t'} = √a'·x̃0 + √(1 − a')·ε̂` (at `t' = 0`, `x̃0` itself). So the
//!    history slots of `x_t` carry the history noised to level `t`, as in training.
//!
//! A budget cut jumps straight to `x̃0`, guided even when the schedule would not guide that
//! step. DDIM starts cold only.
//!
//! A flow field that predicts its end point ([`Objective::FlowEndpoint`]) runs the flow loop
//! above with `v = (ẑ1 − z)/(1 − τ)` computed from its output after step 2.

use crate::{
    BlobError, ConfigError, Error, Vec2,
    budget::{Budget, Unlimited, Work},
    guidance::reward::{GuidanceParams, GuidanceScene, cbf_reward_grad_lanes, goal_reward_grad},
    math::lanes::LANES,
    prior::{DdimStep, Objective, VelocityField, endpoint_to_velocity},
    rng::Gaussian,
};
use heapless::Vec as HVec;

/// Most entries of a flow-time schedule.
pub const MAX_SCHEDULE: usize = 16;
/// Most guidance blocks (distinct `w_safe` values).
pub const MAX_BLOCKS: usize = 8;
/// Most DDIM steps.
pub const MAX_DDIM_STEPS: usize = 1000;
/// The diffusion baselines' safety weights, one per block (reference §7: lower than the
/// flow's `[0.1, 0.3, 0.5, 0.7, 0.9]`, "since diffusion evaluates reward gradients on noisy
/// trajectories and otherwise tends to become overly conservative").
pub const DIFFUSION_W_SAFE: [f32; 5] = [0.1, 0.2, 0.3, 0.4, 0.5];

/// What turns noise into sequences.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Generator {
    /// Euler integration of a flow-matching velocity field over the cold or warm schedule
    /// (Algorithm 1; the CFM planners).
    Flow,
    /// DDIM denoising of an x0-predicting diffusion model (the Diff-MPPI baselines).
    Ddim(DdimConfig),
}

/// Where the guidance rewards and their gradients are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RewardOn {
    /// On the current, partly noisy sequence: the flow's `z` at `τ_i`, DDIM's `x_t` (the
    /// reference's diffusion baseline: "diffusion evaluates reward gradients on noisy
    /// trajectories").
    Noisy,
    /// On the network's clean prediction: the flow's one-jump `ẑ1` (the reference's CFM
    /// sampler, Algorithm 1), DDIM's `x̂0`.
    Predicted,
}

/// DDIM settings; [`Default`] is the reference (50 steps, the last 10 guided, rewards on the
/// noisy sequence).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DdimConfig {
    /// DDIM steps from `t = T` to 0 (η = 0).
    pub steps: usize,
    /// How many of the last steps are guided (≤ `steps`).
    pub guided_steps: usize,
    /// Where the rewards are evaluated.
    pub reward_on: RewardOn,
}

impl Default for DdimConfig {
    fn default() -> Self {
        Self { steps: 50, guided_steps: 10, reward_on: RewardOn::Noisy }
    }
}

/// One DDIM step's coefficients, and whether the rewards see the noisy sequence.
#[derive(Debug, Clone, Copy)]
struct DdimMix {
    step: DdimStep,
    noisy: bool,
}

impl Generator {
    /// Whether this generator samples a model trained for `objective`: the flow either flow
    /// parameterization, DDIM a diffusion model.
    pub fn accepts(self, objective: Objective) -> bool {
        matches!(
            (self, objective),
            (Generator::Flow, Objective::Flow | Objective::FlowEndpoint)
                | (Generator::Ddim(_), Objective::Diffusion(_))
        )
    }
}

/// How guidance gradients are scaled before they are added to the velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GradRescale {
    /// The reference: `ĝ = g·‖v‖/(‖g‖ + 1e-8)`, norms over the whole batch.
    BatchNorm,
    /// Raw gradients (the weights then carry the units).
    Raw,
}

/// Configuration of [`GuidedSampler`]; [`Default`] is the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct SamplerConfig {
    /// Cold-start flow times, increasing from 0 to 1.
    pub cold_schedule: HVec<f32, MAX_SCHEDULE>,
    /// Warm-start flow times, increasing from `τ_0` to 1.
    pub warm_schedule: HVec<f32, MAX_SCHEDULE>,
    /// Safety weight of each block of samples.
    pub w_safe: HVec<f32, MAX_BLOCKS>,
    /// Weight of the goal gradient (0.1).
    pub goal_weight: f32,
    /// Base μ of the per-step markup `μ^(L−1−t)` of the CBF gradient (1.01).
    pub markup: f32,
    /// Gradient scaling rule.
    pub rescale: GradRescale,
    /// Most executed velocities inpainted at the start of each sequence (10).
    pub history: usize,
    /// Reward parameters (scale, radius, α, top-k weights).
    pub guidance: GuidanceParams,
    /// Flow integration (the schedules above) or DDIM denoising.
    pub generator: Generator,
    /// Where the flow evaluates its rewards ([`RewardOn::Predicted`], the reference).
    /// DDIM has its own ([`DdimConfig::reward_on`]).
    pub flow_reward: RewardOn,
    /// How many of the last flow steps are guided; `None` (the reference) guides every
    /// step. Unguided steps follow the field alone. DDIM has its own
    /// ([`DdimConfig::guided_steps`]).
    pub flow_guided_steps: Option<usize>,
}

fn hvec<const C: usize>(xs: &[f32]) -> HVec<f32, C> {
    let mut v = HVec::new();
    for &x in xs.iter().take(C) {
        let _ = v.push(x);
    }
    v
}

impl Default for SamplerConfig {
    fn default() -> Self {
        Self {
            cold_schedule: hvec(&[0.0, 0.5, 0.8, 0.85, 0.9, 0.92, 0.94, 0.96, 0.98, 1.0]),
            warm_schedule: hvec(&[0.8, 0.85, 0.9, 0.92, 0.94, 0.96, 0.98, 1.0]),
            w_safe: hvec(&[0.1, 0.3, 0.5, 0.7, 0.9]),
            goal_weight: 0.1,
            markup: 1.01,
            rescale: GradRescale::BatchNorm,
            history: 10,
            guidance: GuidanceParams::default(),
            generator: Generator::Flow,
            flow_reward: RewardOn::Predicted,
            flow_guided_steps: None,
        }
    }
}

impl SamplerConfig {
    /// Checks every field: both schedules increase strictly within [0, 1], have ≥ 2 entries
    /// and end at 1; there is at least one block and every weight is finite; the markup is
    /// positive; DDIM has 1 to [`MAX_DDIM_STEPS`] steps, at most all guided; the guidance
    /// parameters are valid ([`GuidanceParams::validate`]).
    ///
    /// # Errors
    /// The first field out of range, in declaration order.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let sched_ok = |s: &[f32]| {
            s.len() >= 2
                && s.iter().all(|t| t.is_finite() && (0.0..=1.0).contains(t))
                && s.windows(2).all(|w| w[0] < w[1])
                && s[s.len() - 1] == 1.0
        };
        if !sched_ok(&self.cold_schedule) {
            return Err(ConfigError::ColdSchedule);
        }
        if !sched_ok(&self.warm_schedule) {
            return Err(ConfigError::WarmSchedule);
        }
        if self.w_safe.is_empty() || !self.w_safe.iter().all(|w| w.is_finite()) {
            return Err(ConfigError::SafetyWeights);
        }
        if !self.goal_weight.is_finite() {
            return Err(ConfigError::GoalWeight);
        }
        if !(self.markup.is_finite() && self.markup > 0.0) {
            return Err(ConfigError::Markup);
        }
        if let Generator::Ddim(d) = self.generator
            && (!(1..=MAX_DDIM_STEPS).contains(&d.steps) || d.guided_steps > d.steps)
        {
            return Err(ConfigError::DdimSteps);
        }
        self.guidance.validate()
    }
}

/// The guided sampler's working memory for `S` samples of up to `H` steps: the batch `z`,
/// the velocities `v`, the CBF gradients, [`LANES`] one-jump estimates, `LANES − 1` spare
/// gradient rows (for a short last group) and a sequence of scratch.
#[derive(Debug, Clone)]
pub struct GuidedSampler<const S: usize, const H: usize> {
    z: [[Vec2; H]; S],
    v: [[Vec2; H]; S],
    g_cbf: [[Vec2; H]; S],
    g_goal: [Vec2; S],
    est: [[Vec2; H]; LANES],
    spare: [[Vec2; H]; LANES - 1],
    tmp2: [Vec2; H],
    len: usize,
    steps: usize,
    guided_steps: usize,
    scheduled: usize,
}

impl<const S: usize, const H: usize> Default for GuidedSampler<S, H> {
    fn default() -> Self {
        Self::new()
    }
}

/// How a batch is started.
#[derive(Debug, Clone, Copy)]
pub enum Start<'a> {
    /// From noise at τ = `cold_schedule[0]`.
    Cold,
    /// From a previous sequence (model frame, scaled, at least the batch length long),
    /// noised to τ = `warm_schedule[0]`.
    Warm(&'a [Vec2]),
}

impl<const S: usize, const H: usize> GuidedSampler<S, H> {
    /// Zeroed working memory.
    #[inline(always)] // lets `CfmPlanner::new_in` write it in place
    pub const fn new() -> Self {
        Self::ZEROED
    }

    /// Zeroed working memory, as a constant (built in place, never on the stack).
    const ZEROED: Self = {
        let z = [Vec2::new(0.0, 0.0); H];
        Self {
            z: [z; S],
            v: [z; S],
            g_cbf: [z; S],
            g_goal: [Vec2::new(0.0, 0.0); S],
            est: [z; LANES],
            spare: [z; LANES - 1],
            tmp2: z,
            len: 0,
            steps: 0,
            guided_steps: 0,
            scheduled: 0,
        }
    };

    /// The block (index into `w_safe`) of sample `b` for `blocks` blocks.
    pub fn block_of(b: usize, blocks: usize) -> usize {
        let per = (S / blocks.max(1)).max(1);
        (b / per).min(blocks.max(1) - 1)
    }

    /// Generates `S` guided sequences of length `len`, each beginning with `history`.
    ///
    /// `scene` must be built with the sequence origin `n_h = history.len()` steps back and
    /// `lag = n_h` (see [`GuidanceScene::in_frame`]); the field is conditioned on the goal
    /// relative to that origin. `scratch` is the field's working memory
    /// ([`VelocityField::scratch_len`]).
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for an invalid `cfg`, [`Error::BufferTooSmall`] when `len > H`
    /// or `len` exceeds the field's `max_len`, [`Error::EmptySequence`] when `len` is 0 or not
    /// longer than the history, [`Error::NonFiniteInput`] when the history, warm sequence or
    /// field output is not finite, and the field's own errors.
    #[allow(clippy::too_many_arguments)]
    pub fn sample<V: VelocityField + ?Sized, const N: usize>(
        &mut self,
        field: &V,
        scene: &GuidanceScene<N>,
        cfg: &SamplerConfig,
        history: &[Vec2],
        len: usize,
        start: Start<'_>,
        rng: &mut Gaussian,
        scratch: &mut [f32],
    ) -> Result<(), Error> {
        self.sample_within(field, scene, cfg, history, len, start, rng, scratch, &mut Unlimited)
    }

    /// [`GuidedSampler::sample`] under a [`Budget`]: each flow step is reported as `S`
    /// network evaluations, and when the budget says stop, that step integrates straight to
    /// τ = 1 along its guided velocity and the rest of the schedule is skipped (see
    /// [`crate::budget`]). With [`Unlimited`] the same bits as `sample`.
    ///
    /// # Errors
    /// As [`GuidedSampler::sample`].
    #[allow(clippy::too_many_arguments)]
    pub fn sample_within<V: VelocityField + ?Sized, const N: usize>(
        &mut self,
        field: &V,
        scene: &GuidanceScene<N>,
        cfg: &SamplerConfig,
        history: &[Vec2],
        len: usize,
        start: Start<'_>,
        rng: &mut Gaussian,
        scratch: &mut [f32],
        budget: &mut dyn Budget,
    ) -> Result<(), Error> {
        cfg.validate()?;
        if len > H || len > field.max_len() {
            return Err(Error::BufferTooSmall);
        }
        let nh = history.len();
        if len == 0 || nh >= len {
            return Err(Error::EmptySequence);
        }
        if history.iter().any(|h| !(h.x.is_finite() && h.y.is_finite())) {
            return Err(Error::NonFiniteInput);
        }
        // The DDIM schedule, when denoising (and the model must be a diffusion model).
        // An end-point flow field's output becomes a velocity after each evaluation.
        let objective = field.objective();
        if !cfg.generator.accepts(objective) {
            return Err(Error::InvalidModel(BlobError::Objective));
        }
        let endpoint = objective == Objective::FlowEndpoint;
        let ddim = match (cfg.generator, objective) {
            (Generator::Ddim(d), Objective::Diffusion(sched)) => Some((d, sched)),
            _ => None,
        };
        let schedule: &[f32] = match (start, ddim) {
            (Start::Cold, _) => {
                for row in self.z.iter_mut() {
                    rng.fill_vec2(&mut row[..len]);
                }
                &cfg.cold_schedule
            }
            (Start::Warm(_), Some(_)) => return Err(Error::InvalidConfig(ConfigError::DdimWarmStart)),
            (Start::Warm(prev), None) => {
                if prev.len() < len {
                    return Err(Error::BufferTooSmall);
                }
                if prev[..len].iter().any(|h| !(h.x.is_finite() && h.y.is_finite())) {
                    return Err(Error::NonFiniteInput);
                }
                let t0 = cfg.warm_schedule[0];
                for row in self.z.iter_mut() {
                    rng.fill_vec2(&mut row[..len]);
                    for (x, p) in row[..len].iter_mut().zip(prev) {
                        *x = p * t0 + *x * (1.0 - t0);
                    }
                }
                &cfg.warm_schedule
            }
        };
        let n_steps = match ddim {
            Some((d, _)) => d.steps,
            None => schedule.len() - 1,
        };
        self.len = len;
        self.steps = 0;
        self.guided_steps = 0;
        self.scheduled = n_steps;
        let goal = scene.goal() - scene.origin();
        let blocks = cfg.w_safe.len();
        for i in 0..n_steps {
            let last = i + 1 == n_steps;
            // This step: flow time (the network's time input), Euler step, and for DDIM the
            // mixing coefficients of x_t and x_t' and whether it is guided.
            let (tau, mut dtau, mix, guided) = match ddim {
                None => {
                    let guided = cfg.flow_guided_steps.is_none_or(|k| i + k >= n_steps);
                    (schedule[i], schedule[i + 1] - schedule[i], None, guided)
                }
                Some((d, sched)) => {
                    let step = sched.ddim_step(i, d.steps);
                    let m = DdimMix { step, noisy: d.reward_on == RewardOn::Noisy };
                    (step.tau, 0.0, Some(m), i + d.guided_steps >= d.steps)
                }
            };
            // Flow: the clean history in z. DDIM keeps the noised history of the last update
            // (`√a'·h + √(1−a')·ε̂`), which is what the network was trained to see.
            if mix.is_none() {
                for row in self.z.iter_mut() {
                    row[..nh].copy_from_slice(history);
                }
            }
            self.eval_field(field, goal, tau, scratch)?;
            if endpoint {
                for (zr, vr) in self.z.iter().zip(self.v.iter_mut()) {
                    endpoint_to_velocity(&zr[..len], &mut vr[..len], tau);
                }
            }
            // The budget hears of every step once its network evaluations are done; a cut one
            // jumps to τ = 1 (DDIM: to x̃0) and ends the schedule. A cut step is always guided,
            // so that a cut before the guided steps still leaves guided samples.
            let cut = budget.spend(Work::FlowStep { evaluations: S as u32 }) && !last;
            if cut {
                dtau = 1.0 - tau;
            }
            let guided = guided || cut;
            let (mut v2, mut gc2, mut gg2) = (0.0f32, 0.0f32, 0.0f32);
            // LANES one-jump estimates at a time share one CBF pass; every sum still runs
            // sample by sample. A short last group repeats its last sample into spare rows.
            for first in (0..S).step_by(LANES) {
                if !guided {
                    break;
                }
                let real = (S - first).min(LANES);
                for (l, est) in self.est.iter_mut().enumerate() {
                    let b = first + l.min(real - 1);
                    let (z, v) = (&self.z[b][..len], &self.v[b][..len]);
                    match mix {
                        None => {
                            let noisy = cfg.flow_reward == RewardOn::Noisy;
                            for t in 0..len {
                                est[t] = if noisy { z[t] } else { z[t] + v[t] * (1.0 - tau) };
                                if l < real {
                                    v2 += v[t].norm_squared();
                                }
                            }
                        }
                        Some(m) => {
                            for t in 0..len {
                                est[t] = if m.noisy { z[t] } else { v[t] };
                                if l < real {
                                    v2 += (v[t] - z[t]).norm_squared();
                                }
                            }
                        }
                    }
                    est[..nh].copy_from_slice(history);
                }
                let rows: [&[Vec2]; LANES] = core::array::from_fn(|l| &self.est[l][..len]);
                let mut out = self.g_cbf[first..first + real].iter_mut().chain(self.spare.iter_mut());
                let mut grads: [&mut [Vec2]; LANES] =
                    core::array::from_fn(|_| out.next().map_or(&mut [][..], |r| &mut r[..len]));
                cbf_reward_grad_lanes(scene, &rows, len, &mut grads)?;
                for l in 0..real {
                    let b = first + l;
                    goal_reward_grad(scene, &self.est[l][..len], &mut self.tmp2[..len])?;
                    // The goal gradient is the same at every step (reward module docs).
                    self.g_goal[b] = self.tmp2[len - 1];
                    let gc = &mut self.g_cbf[b][..len];
                    for g in gc[..nh].iter_mut() {
                        *g = Vec2::zeros();
                    }
                    gc2 += gc.iter().map(|g| g.norm_squared()).sum::<f32>();
                    gg2 += (len - nh) as f32 * self.g_goal[b].norm_squared();
                }
            }
            let (kc, kg) = match cfg.rescale {
                _ if !guided => (0.0, 0.0),
                GradRescale::BatchNorm => {
                    let vn = crate::math::lanes::sqrt(v2);
                    (vn / (crate::math::lanes::sqrt(gc2) + 1e-8), vn / (crate::math::lanes::sqrt(gg2) + 1e-8))
                }
                GradRescale::Raw => (1.0, 1.0),
            };
            for b in 0..S {
                let ws = cfg.w_safe[Self::block_of(b, blocks)] * kc;
                let gg = self.g_goal[b] * (cfg.goal_weight * kg);
                let mut markup = 1.0f32;
                match mix {
                    None if !guided => {
                        for t in 0..len {
                            self.z[b][t] += self.v[b][t] * dtau;
                        }
                    }
                    None => {
                        for t in (0..len).rev() {
                            let goal_term = if t >= nh { gg } else { Vec2::zeros() };
                            let vt = self.v[b][t] + goal_term + self.g_cbf[b][t] * (ws * markup);
                            self.z[b][t] += vt * dtau;
                            markup *= cfg.markup;
                        }
                    }
                    Some(m) => {
                        // x̂0 in v; x_t in z. Unguided steps add nothing (kc = kg = 0 would
                        // still multiply stale gradients: skip them).
                        let step = if cut { m.step.to_clean() } else { m.step };
                        for t in (0..len).rev() {
                            let x0 = self.v[b][t];
                            let guided_x0 = if t < nh {
                                history[t]
                            } else if guided {
                                x0 + gg + self.g_cbf[b][t] * (ws * markup)
                            } else {
                                x0
                            };
                            self.z[b][t] = step.next(self.z[b][t], x0, guided_x0);
                            markup *= cfg.markup;
                        }
                    }
                }
            }
            self.steps = i + 1;
            self.guided_steps += guided as usize;
            if cut {
                break;
            }
        }
        for row in self.z.iter_mut() {
            row[..nh].copy_from_slice(history);
        }
        Ok(())
    }

    fn eval_field<V: VelocityField + ?Sized>(
        &mut self,
        field: &V,
        goal: Vec2,
        tau: f32,
        scratch: &mut [f32],
    ) -> Result<(), Error> {
        let len = self.len;
        // The field wants a dense B×len batch; rows here are H long, so pack and unpack in
        // place when len < H (row b moves to offset b·len, which never overtakes row b's data).
        if len == H {
            let r = field.eval_batch(self.z.as_flattened(), len, goal, tau, self.v.as_flattened_mut(), scratch);
            return self.check_v(r);
        }
        let zf = self.z.as_flattened_mut();
        for b in 1..S {
            zf.copy_within(b * H..b * H + len, b * len);
        }
        let r = field.eval_batch(&zf[..S * len], len, goal, tau, &mut self.v.as_flattened_mut()[..S * len], scratch);
        for b in (1..S).rev() {
            zf.copy_within(b * len..b * len + len, b * H);
        }
        let vf = self.v.as_flattened_mut();
        for b in (1..S).rev() {
            vf.copy_within(b * len..b * len + len, b * H);
        }
        self.check_v(r)
    }

    fn check_v(&self, r: Result<(), Error>) -> Result<(), Error> {
        r?;
        let len = self.len;
        if self.v.iter().any(|row| row[..len].iter().any(|x| !(x.x.is_finite() && x.y.is_finite()))) {
            return Err(Error::NonFiniteInput);
        }
        Ok(())
    }

    /// Sample `b` of the last batch (model frame, scaled, the batch length long, history
    /// included); `None` past `S`.
    pub fn sequence(&self, b: usize) -> Option<&[Vec2]> {
        self.z.get(b).map(|row| &row[..self.len])
    }

    /// Flow steps the last batch ran (its schedule's length less one, unless a budget cut it).
    pub fn flow_steps(&self) -> usize {
        self.steps
    }

    /// Steps of the last batch whose rewards and gradients were computed (all of them for the
    /// flow; DDIM's last `guided_steps`).
    pub fn guided_steps(&self) -> usize {
        self.guided_steps
    }

    /// Whether a budget cut the last batch's schedule short.
    pub fn was_cut(&self) -> bool {
        self.steps < self.scheduled
    }

    /// Length of the sequences of the last batch.
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` before the first batch.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of samples `S`.
    pub const fn samples(&self) -> usize {
        S
    }
}
