//! Model-predictive path integral control (Williams et al. 2016) with O(horizon) memory,
//! and mode-selective MPPI over a set of candidate sequences.
//!
//! One MPPI update around a nominal control sequence `ū` (robot controls, length `h`):
//! draw `K` perturbed sequences `u_k = clamp(ū + σ∘ε_k)`, `ε_k ~ N(0, I)`, roll each out
//! through the robot model and score it with [`CostParams::rollout_cost`], and return the
//! softmax-weighted mean `Σ_k w_k u_k` with `w_k ∝ exp(−(c_k − min c)/λ)`. As in the
//! reference, the unperturbed nominal is not one of the samples.
//!
//! The weighted mean is accumulated in a **single pass** with a running minimum: when a
//! sample beats the current minimum `m`, the accumulated sums are rescaled by
//! `exp(−(m − c)/λ)`. So memory is [`LANES`] + 1 sequences (the samples being scored and the
//! weighted sum) and one row of noise, whatever the number of samples, and the result equals
//! the two-pass softmax to float rounding. Samples with a non-finite cost get zero weight; if
//! every sample does, the nominal is returned unchanged.
//!
//! Draw order (part of the determinism contract): sample by sample, step by step, the
//! first control component before the second, all from the one [`Gaussian`] passed in.
//! Samples are rolled out [`LANES`] at a time ([`CostParams::rollout_costs`]) and folded
//! into the weighted mean in sample order, so the result is the same bits as one sample at
//! a time.

use crate::{
    ConfigError, Error, RobotModel, Vec2,
    budget::{Budget, Unlimited, Work},
    math::lanes::LANES,
    math::lowest::LowestK,
    refine::cost::CostParams,
    rng::Gaussian,
    scene::Prediction,
};

/// How the planning horizon evolves over an episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HorizonMode {
    /// The reference's shrinking horizon: at episode step `t` plan `episode_steps − t` steps
    /// (at least 1), so every plan ends at the episode's end.
    Shrinking {
        /// Episode length in steps (80 in the reference).
        episode_steps: usize,
    },
    /// A fixed horizon of the planner's full capacity at every step.
    Receding,
}

impl HorizonMode {
    /// The horizon at episode step `t` for a planner of capacity `capacity`.
    pub fn horizon(self, t: usize, capacity: usize) -> usize {
        match self {
            HorizonMode::Shrinking { episode_steps } => episode_steps.saturating_sub(t).clamp(1, capacity.max(1)),
            HorizonMode::Receding => capacity.max(1),
        }
    }
}

/// Parameters of one MPPI optimisation. [`Default`] gives the reference values for the
/// unicycle; see [`MppiParams::sigma_for`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MppiParams {
    /// Number of perturbed rollouts per iteration.
    pub samples: usize,
    /// Softmax temperature λ (0.1).
    pub lambda: f32,
    /// Standard deviation of the perturbation per control component, in the model's units.
    pub sigma: Vec2,
    /// Number of MPPI updates, each around the previous result (1 in the reference).
    pub iterations: usize,
}

impl Default for MppiParams {
    fn default() -> Self {
        Self { samples: 200, lambda: 0.1, sigma: Vec2::new(0.3, 0.6), iterations: 1 }
    }
}

impl MppiParams {
    /// The reference perturbation σ for a robot model: (0.3 m/s, 0.6 rad/s) for the unicycle,
    /// (0.4, 0.4) m/s² for the double integrator, (0.4, 0.4) m/s for the single integrator.
    pub fn sigma_for(kind: crate::RobotKind) -> Vec2 {
        match kind {
            crate::RobotKind::Unicycle => Vec2::new(0.3, 0.6),
            crate::RobotKind::DoubleIntegrator | crate::RobotKind::SingleIntegrator => Vec2::new(0.4, 0.4),
        }
    }

    /// What [`Mppi::optimize`] needs of the parameters: λ finite and positive, σ finite and
    /// ≥ 0 (it accepts 0 samples or iterations).
    fn check_optimizer(&self) -> Result<(), ConfigError> {
        if !(self.lambda.is_finite() && self.lambda > 0.0) {
            return Err(ConfigError::MppiLambda);
        }
        if !(self.sigma.x.is_finite() && self.sigma.y.is_finite() && self.sigma.x >= 0.0 && self.sigma.y >= 0.0) {
            return Err(ConfigError::MppiSigma);
        }
        Ok(())
    }

    /// Checks every field: at least one sample and one iteration, λ finite and positive, σ
    /// finite and ≥ 0. ([`Mppi::optimize`] itself accepts 0 samples or iterations and then
    /// returns the nominal unchanged; a planner configuration does not.)
    ///
    /// # Errors
    /// The first field out of range; its [`ConfigError::field`] is relative to the section.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.samples == 0 {
            return Err(ConfigError::MppiSamples);
        }
        self.check_optimizer()?;
        if self.iterations == 0 {
            return Err(ConfigError::MppiIterations);
        }
        Ok(())
    }
}

impl HorizonMode {
    /// Checks that a shrinking horizon has an episode of at least one step.
    ///
    /// # Errors
    /// [`ConfigError::EpisodeSteps`].
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            HorizonMode::Shrinking { episode_steps: 0 } => Err(ConfigError::EpisodeSteps),
            _ => Ok(()),
        }
    }
}

/// The working memory of MPPI for horizons up to `H`: [`LANES`] sample sequences scored
/// together, their noise, and the weighted sum; independent of the number of samples.
#[derive(Debug, Clone)]
pub struct Mppi<const H: usize> {
    samples: [[Vec2; H]; LANES],
    noise: [[f32; 2]; H],
    acc: [Vec2; H],
}

impl<const H: usize> Default for Mppi<H> {
    fn default() -> Self {
        Self::new()
    }
}

/// What one MPPI optimisation did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MppiOutcome {
    /// Lowest sample cost seen in the last iteration (`+∞` if none was finite).
    pub best_sample_cost: f32,
    /// Rollouts whose cost was finite, over all iterations.
    pub finite_samples: usize,
}

impl<const H: usize> Mppi<H> {
    /// Empty working memory.
    pub const fn new() -> Self {
        let z = [Vec2::new(0.0, 0.0); H];
        Self { samples: [z; LANES], noise: [[0.0; 2]; H], acc: z }
    }

    /// Replaces `seq` (robot controls, `seq.len() ≤ H`) by its MPPI update(s).
    ///
    /// `u_before` is the control before `seq[0]` (for the smoothness cost).
    ///
    /// # Errors
    /// [`Error::EmptySequence`], [`Error::BufferTooSmall`] when `seq.len() > H`,
    /// [`Error::InvalidConfig`] for a non-positive λ or a negative or non-finite σ.
    #[allow(clippy::too_many_arguments)]
    pub fn optimize<const N: usize, M: RobotModel + ?Sized>(
        &mut self,
        model: &M,
        pred: &Prediction<N, H>,
        cost: &CostParams,
        params: &MppiParams,
        rng: &mut Gaussian,
        u_before: Vec2,
        seq: &mut [Vec2],
    ) -> Result<MppiOutcome, Error> {
        let h = seq.len();
        if h == 0 {
            return Err(Error::EmptySequence);
        }
        if h > H {
            return Err(Error::BufferTooSmall);
        }
        params.check_optimizer()?;
        let limits = model.limits();
        let inv_lambda = 1.0 / params.lambda;
        let mut outcome = MppiOutcome { best_sample_cost: f32::INFINITY, finite_samples: 0 };
        for _ in 0..params.iterations {
            let mut min_cost = f32::INFINITY;
            let mut weight_sum = 0.0f32;
            for a in self.acc[..h].iter_mut() {
                *a = Vec2::zeros();
            }
            let mut done = 0;
            while done < params.samples {
                // A group of up to LANES samples, drawn in sample order and scored together;
                // lanes past the group's end repeat its first sample and are not used.
                let n = (params.samples - done).min(LANES);
                for l in 0..n {
                    rng.fill(self.noise[..h].as_flattened_mut());
                    for ((s, u), e) in self.samples[l][..h].iter_mut().zip(seq.iter()).zip(&self.noise[..h]) {
                        *s = limits.clamp(u + params.sigma.component_mul(&Vec2::new(e[0], e[1])));
                    }
                }
                let rows: [&[Vec2]; LANES] = core::array::from_fn(|l| &self.samples[if l < n { l } else { 0 }][..h]);
                let costs = cost.rollout_costs(model, pred, &rows, u_before);
                for (l, &c) in costs.iter().enumerate().take(n) {
                    if !c.is_finite() {
                        continue;
                    }
                    outcome.finite_samples += 1;
                    let w = if c < min_cost {
                        // New minimum: rescale what was accumulated to the new reference.
                        let f = if min_cost.is_finite() { libm::expf(-(min_cost - c) * inv_lambda) } else { 0.0 };
                        weight_sum *= f;
                        for a in self.acc[..h].iter_mut() {
                            *a *= f;
                        }
                        min_cost = c;
                        1.0
                    } else {
                        libm::expf(-(c - min_cost) * inv_lambda)
                    };
                    weight_sum += w;
                    for (a, s) in self.acc[..h].iter_mut().zip(self.samples[l][..h].iter()) {
                        *a += s * w;
                    }
                }
                done += n;
            }
            outcome.best_sample_cost = min_cost;
            if weight_sum > 0.0 && weight_sum.is_finite() {
                let inv = 1.0 / weight_sum;
                for (u, a) in seq.iter_mut().zip(self.acc[..h].iter()) {
                    *u = limits.clamp(a * inv);
                }
            }
        }
        Ok(outcome)
    }
}

/// Mode-selective MPPI: score `K` candidates, refine the `K*` cheapest each with its own
/// MPPI run, return the cheapest refined one. `H` is the horizon capacity, `KS` = `K*`.
#[derive(Debug, Clone)]
pub struct ModeSelectiveMppi<const H: usize, const KS: usize> {
    mppi: Mppi<H>,
    refined: [[Vec2; H]; KS],
    refined_cost: [f32; KS],
    chosen: [usize; KS],
    n_modes: usize,
    n_chosen: usize,
}

impl<const H: usize, const KS: usize> Default for ModeSelectiveMppi<H, KS> {
    fn default() -> Self {
        Self::new()
    }
}

/// The result of [`ModeSelectiveMppi::refine`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModeChoice {
    /// Index (into the candidates) of the mode whose refinement won.
    pub candidate: usize,
    /// Slot of the winning refinement, for [`ModeSelectiveMppi::refined`].
    pub slot: usize,
    /// Rollout cost of the winning refined sequence.
    pub cost: f32,
}

impl<const H: usize, const KS: usize> ModeSelectiveMppi<H, KS> {
    /// Empty working memory.
    pub const fn new() -> Self {
        Self {
            mppi: Mppi::new(),
            refined: [[Vec2::new(0.0, 0.0); H]; KS],
            refined_cost: [f32::INFINITY; KS],
            chosen: [0; KS],
            n_modes: 0,
            n_chosen: 0,
        }
    }

    /// Refines the `min(modes, KS)` best of `candidates` (robot controls): candidate `i` is
    /// `candidates[i·stride .. i·stride + h]`, so a flat buffer of any row length works.
    ///
    /// The selection score is [`CostParams::selection_score`] against `previous` (the
    /// previous optimum aligned to now, `h` long or shorter). Modes are refined one after
    /// the other with the same `rng`, so the result is deterministic for its seed.
    ///
    /// # Errors
    /// [`Error::EmptySequence`] when there is no candidate, `modes == 0` or `h == 0`,
    /// [`Error::BufferTooSmall`] when `h > H` or `h > stride`, and the errors of
    /// [`Mppi::optimize`].
    #[allow(clippy::too_many_arguments)]
    pub fn refine<const N: usize, M: RobotModel + ?Sized>(
        &mut self,
        model: &M,
        pred: &Prediction<N, H>,
        cost: &CostParams,
        params: &MppiParams,
        rng: &mut Gaussian,
        u_before: Vec2,
        previous: &[Vec2],
        candidates: &[Vec2],
        stride: usize,
        h: usize,
        modes: usize,
    ) -> Result<ModeChoice, Error> {
        self.refine_within(
            model,
            pred,
            cost,
            params,
            rng,
            u_before,
            previous,
            candidates,
            stride,
            h,
            modes,
            &mut Unlimited,
        )
    }

    /// [`ModeSelectiveMppi::refine`] under a [`Budget`] (see
    /// [`ModeSelectiveMppi::refine_chosen_within`]).
    ///
    /// # Errors
    /// As [`ModeSelectiveMppi::refine`].
    #[allow(clippy::too_many_arguments)]
    pub fn refine_within<const N: usize, M: RobotModel + ?Sized>(
        &mut self,
        model: &M,
        pred: &Prediction<N, H>,
        cost: &CostParams,
        params: &MppiParams,
        rng: &mut Gaussian,
        u_before: Vec2,
        previous: &[Vec2],
        candidates: &[Vec2],
        stride: usize,
        h: usize,
        modes: usize,
        budget: &mut dyn Budget,
    ) -> Result<ModeChoice, Error> {
        if candidates.len() < h || h == 0 || KS == 0 || modes == 0 {
            return Err(Error::EmptySequence);
        }
        if h > H || h > stride {
            return Err(Error::BufferTooSmall);
        }
        // The KS lowest selection scores, ascending; ties keep the earlier candidate.
        let mut best = LowestK::<f32, KS>::new(f32::INFINITY);
        let count = (candidates.len() - h) / stride + 1;
        let row = |i: usize| &candidates[i * stride..i * stride + h];
        cost.for_each_rollout_cost(model, pred, count, row, u_before, |i, c| {
            best.offer(cost.selection_score_of(c, row(i), previous), i);
        });
        // At least one candidate was offered and KS > 0, so `best` is not empty; the first
        // `modes` of the ascending list are the `modes` lowest.
        let best = best.as_slice();
        let mut chosen = [0usize; KS];
        let n = best.len().min(modes);
        for (c, b) in chosen.iter_mut().zip(&best[..n]) {
            *c = b.1;
        }
        self.refine_chosen_within(model, pred, cost, params, rng, u_before, candidates, stride, h, &chosen[..n], budget)
    }

    /// Refines the candidates `chosen` (indices, at most `KS`, in the order given) each with
    /// its own MPPI run and returns the cheapest refined one: the refinement half of
    /// [`ModeSelectiveMppi::refine`], for a caller that selects the modes itself.
    ///
    /// # Errors
    /// [`Error::EmptySequence`] when `chosen` is empty or `h == 0`, [`Error::BufferTooSmall`]
    /// when `chosen` has more than `KS` entries, `h > H`, `h > stride` or an index is past
    /// the candidates, and the errors of [`Mppi::optimize`].
    #[allow(clippy::too_many_arguments)]
    pub fn refine_chosen<const N: usize, M: RobotModel + ?Sized>(
        &mut self,
        model: &M,
        pred: &Prediction<N, H>,
        cost: &CostParams,
        params: &MppiParams,
        rng: &mut Gaussian,
        u_before: Vec2,
        candidates: &[Vec2],
        stride: usize,
        h: usize,
        chosen: &[usize],
    ) -> Result<ModeChoice, Error> {
        self.refine_chosen_within(
            model,
            pred,
            cost,
            params,
            rng,
            u_before,
            candidates,
            stride,
            h,
            chosen,
            &mut Unlimited,
        )
    }

    /// [`ModeSelectiveMppi::refine_chosen`] under a [`Budget`]: each refined mode is reported
    /// with its rollouts, and when the budget says stop no further mode is refined (the first
    /// always is); the cheapest refined one wins. With [`Unlimited`] the same bits as
    /// `refine_chosen`.
    ///
    /// # Errors
    /// As [`ModeSelectiveMppi::refine_chosen`].
    #[allow(clippy::too_many_arguments)]
    pub fn refine_chosen_within<const N: usize, M: RobotModel + ?Sized>(
        &mut self,
        model: &M,
        pred: &Prediction<N, H>,
        cost: &CostParams,
        params: &MppiParams,
        rng: &mut Gaussian,
        u_before: Vec2,
        candidates: &[Vec2],
        stride: usize,
        h: usize,
        chosen: &[usize],
        budget: &mut dyn Budget,
    ) -> Result<ModeChoice, Error> {
        if chosen.is_empty() || h == 0 {
            return Err(Error::EmptySequence);
        }
        if chosen.len() > KS || h > H || h > stride {
            return Err(Error::BufferTooSmall);
        }
        if chosen
            .iter()
            .any(|&i| i.checked_mul(stride).and_then(|o| o.checked_add(h)).is_none_or(|e| e > candidates.len()))
        {
            return Err(Error::BufferTooSmall);
        }
        self.n_modes = chosen.len();
        self.n_chosen = chosen.len();
        let mut winner = ModeChoice { candidate: chosen[0], slot: 0, cost: f32::INFINITY };
        let rollouts = u32::try_from(params.samples.saturating_mul(params.iterations)).unwrap_or(u32::MAX);
        for (slot, &idx) in chosen.iter().enumerate() {
            self.chosen[slot] = idx;
            let seq = &mut self.refined[slot][..h];
            seq.copy_from_slice(&candidates[idx * stride..idx * stride + h]);
            self.mppi.optimize(model, pred, cost, params, rng, u_before, seq)?;
            if budget.spend(Work::Mode { rollouts }) && slot + 1 < chosen.len() {
                self.n_modes = slot + 1;
                break;
            }
        }
        // The refined plans' costs, LANES at a time (they draw nothing, so the order is free).
        let (refined, refined_cost, chosen) = (&self.refined, &mut self.refined_cost, &self.chosen);
        cost.for_each_rollout_cost(
            model,
            pred,
            self.n_modes,
            |slot| &refined[slot][..h],
            u_before,
            |slot, c| {
                refined_cost[slot] = c;
                if c < winner.cost {
                    winner = ModeChoice { candidate: chosen[slot], slot, cost: c };
                }
            },
        );
        Ok(winner)
    }

    /// The refined sequence in `slot` (full capacity; the first `h` are meaningful).
    pub fn refined(&self, slot: usize) -> Option<&[Vec2; H]> {
        self.refined.get(slot).filter(|_| slot < self.n_modes)
    }

    /// Whether a budget stopped the last call before every chosen mode was refined.
    pub fn was_cut(&self) -> bool {
        self.n_modes < self.n_chosen
    }

    /// Number of modes refined by the last call.
    pub fn modes(&self) -> usize {
        self.n_modes
    }

    /// Candidate index and cost of each refined mode of the last call.
    pub fn mode_costs(&self) -> impl Iterator<Item = (usize, f32)> + '_ {
        self.chosen.iter().copied().zip(self.refined_cost.iter().copied()).take(self.n_modes)
    }
}
