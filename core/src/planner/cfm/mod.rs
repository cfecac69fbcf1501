//! The CFM planners: "cfm", "cfm-mppi" and "cfm-mppi-star" (the released method).
//!
//! One step: build the guided sampler's frame from the observation (origin where the robot
//! was `n_h` steps ago, model +x along [`FrameAxis`]), generate `S` guided velocity sequences
//! (cold the first time, warm from the previous winner after that), convert each into robot
//! controls by closed-loop tracking from the current state, then
//! - [`Refinement::None`] ("cfm"): execute the cheapest sample under the MPPI cost;
//! - [`Refinement::Joint`] ("cfm-mppi"): one MPPI update whose samples are the `S` CFM
//!   sequences (softmax-weighted mean of their controls);
//! - [`Refinement::ModeSelective`] ("cfm-mppi-star"): the `K*` = `KS` best by the selection
//!   score, each refined by its own MPPI run, the cheapest refined one executed.
//!
//! The warm start keeps the winning CFM sample (before refinement, as the reference) or,
//! with [`WarmSource::Refined`], the single-integrator velocities of the refined plan (as
//! the paper's text says). The history pushed each step is the robot's observed velocity.

use super::{Plan, Planner};
use crate::{
    BlobError, DT, Error, Observation, Robot, RobotKind, RobotModel, RobotState, Scene, Vec2,
    budget::{Budget, Unlimited},
    guidance::reward::{GuidanceScene, WorldToModel},
    guidance::sampler::{Generator, GuidedSampler, Start},
    math::lanes::LANES,
    prior::{Scratch, VelocityField},
    refine::mppi::ModeSelectiveMppi,
    rng::Gaussian,
    scene::Prediction,
    select::select_diverse,
};
use core::mem::MaybeUninit;
use heapless::Deque;

mod candidates;
mod config;

use candidates::tracked_velocities;
pub use config::*;

/// A CFM planner with `S` samples, horizon capacity `H`, `KS` refined modes, up to `N`
/// humans and `W` floats of field scratch.
pub struct CfmPlanner<V, const N: usize, const S: usize, const H: usize, const KS: usize, const W: usize> {
    field: V,
    robot: Robot,
    cfg: CfmPlannerConfig,
    scene: Scene<N>,
    pred: Prediction<N, H>,
    sampler: GuidedSampler<S, H>,
    controls: [[Vec2; H]; S],
    costs: [f32; S],
    keys: [Vec2; S],
    modes: ModeSelectiveMppi<H, KS>,
    scratch: Scratch<W>,
    rng: Gaussian,
    history: Deque<Vec2, MAX_HISTORY>,
    hist_model: [Vec2; MAX_HISTORY],
    warm: [Vec2; H],
    prev_world: [Vec2; H],
    prev_len: usize,
    prev_opt: [Vec2; H],
    prev_opt_len: usize,
    solution: [Vec2; H],
    tmp: [Vec2; H],
    horizon: usize,
    step: usize,
    cut: bool,
    restarted: bool,
    /// The kept previous plan won the last step.
    kept_won: bool,
    /// The braking plan won the last step.
    brake_won: bool,
    /// The goal plan won the last step.
    goal_won: bool,
}

impl<V: VelocityField, const N: usize, const S: usize, const H: usize, const KS: usize, const W: usize>
    CfmPlanner<V, N, S, H, KS, W>
{
    /// A planner for `robot` with the velocity field `field`, seeded with `seed`.
    ///
    /// The planner is returned by value: in the paper configuration that is about 0.7 MB,
    /// which may pass through the stack. [`CfmPlanner::new_in`] builds it in place instead.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when [`CfmPlannerConfig::validate`] fails (it says which
    /// field), [`Error::BufferTooSmall`] when `W` is less than the field
    /// needs at its longest sequence.
    pub fn new(field: V, robot: Robot, cfg: CfmPlannerConfig, seed: u64) -> Result<Self, Error> {
        Self::check(&field, &cfg)?;
        Ok(Self::assemble(field, robot, cfg, seed))
    }

    /// [`CfmPlanner::new`] written straight into caller-owned memory (a `static`, a
    /// `Box::new_uninit`), so that no copy of the planner is made on the stack. On error
    /// `slot` is left as it was.
    ///
    /// # Errors
    /// As [`CfmPlanner::new`].
    pub fn new_in(
        slot: &mut MaybeUninit<Self>,
        field: V,
        robot: Robot,
        cfg: CfmPlannerConfig,
        seed: u64,
    ) -> Result<&mut Self, Error> {
        Self::check(&field, &cfg)?;
        Ok(slot.write(Self::assemble(field, robot, cfg, seed)))
    }

    /// Floats of field scratch this planner needs with `field`: `W` must be at least this
    /// (for a model known at compile time, [`crate::prior::blob::MlpHparams::scratch_len`]
    /// gives it as a constant, e.g. `MLP_H128.scratch_len(80)`).
    pub fn scratch_needed(field: &V) -> usize {
        field.scratch_len(field.max_len().min(H))
    }

    /// Rejected at compile time (when the type is used): no samples, no horizon, no modes.
    const SIZES_ARE_POSITIVE: () = assert!(S > 0 && H > 0 && KS > 0, "CfmPlanner needs S, H and KS of at least 1");

    fn check(field: &V, cfg: &CfmPlannerConfig) -> Result<(), Error> {
        let () = Self::SIZES_ARE_POSITIVE;
        cfg.validate()?;
        if Self::scratch_needed(field) > W {
            return Err(Error::BufferTooSmall);
        }
        if !cfg.sampler.generator.accepts(field.objective()) {
            return Err(Error::InvalidModel(BlobError::Objective));
        }
        Ok(())
    }

    /// The planner's value; inlined so that [`CfmPlanner::new_in`] writes each part in place.
    #[inline(always)]
    fn assemble(field: V, robot: Robot, cfg: CfmPlannerConfig, seed: u64) -> Self {
        let z = [Vec2::new(0.0, 0.0); H];
        let normals = cfg.normals;
        Self {
            field,
            robot,
            cfg,
            scene: Scene::empty(),
            pred: Prediction::new(),
            sampler: GuidedSampler::new(),
            controls: [z; S],
            costs: [f32::INFINITY; S],
            keys: [Vec2::new(0.0, 0.0); S],
            modes: ModeSelectiveMppi::new(),
            scratch: Scratch::new(),
            rng: Gaussian::with_method(seed, normals),
            history: Deque::new(),
            hist_model: [Vec2::new(0.0, 0.0); MAX_HISTORY],
            warm: z,
            prev_world: z,
            prev_len: 0,
            prev_opt: z,
            prev_opt_len: 0,
            solution: z,
            tmp: z,
            horizon: 0,
            step: 0,
            cut: false,
            restarted: false,
            kept_won: false,
            brake_won: false,
            goal_won: false,
        }
    }

    /// The model-frame axis (rad, world) for the current scene.
    fn axis(&self) -> f32 {
        let s = self.scene.robot();
        match (self.cfg.axis, self.robot.kind()) {
            (FrameAxis::World, _) => 0.0,
            (FrameAxis::Heading, RobotKind::Unicycle) => s.heading,
            (FrameAxis::Heading, _) if crate::math::lanes::norm(s.vel) > 0.05 => libm::atan2f(s.vel.y, s.vel.x),
            (FrameAxis::Heading, _) => {
                let d = self.scene.goal() - s.pos;
                if crate::math::lanes::norm(d) > 1e-6 { libm::atan2f(d.y, d.x) } else { 0.0 }
            }
        }
    }

    /// The robot controls of guided sample `b` at the last step (the horizon long).
    pub fn sample_controls(&self, b: usize) -> Option<&[Vec2]> {
        self.controls.get(b).map(|c| &c[..self.horizon])
    }

    /// The sequence that warm-starts the next step's generation: world-frame velocities of the
    /// robot's tracked point, m/s, one per step of the last plan's horizon. With
    /// [`WarmSource::CfmSample`] the winning guided sample before refinement, with
    /// [`WarmSource::Refined`] the refined plan rolled out through the robot model and
    /// differenced; empty before the first plan and when warm starts are off.
    pub fn warm_start(&self) -> &[Vec2] {
        if self.cfg.warm.is_none() { &[] } else { &self.prev_world[..self.prev_len] }
    }

    /// Whether the last step sampled cold because its warm start ran into the humans'
    /// prediction ([`CfmPlannerConfig::restart_clearance_m`]).
    pub fn restarted(&self) -> bool {
        self.restarted
    }

    /// Whether the last step's plan came from the previous one, kept as a candidate
    /// ([`CfmPlannerConfig::keep_previous_plan`]), rather than from a guided sample.
    pub fn kept_previous_plan(&self) -> bool {
        self.kept_won
    }

    /// Whether the last step's plan came from the braking candidate
    /// ([`CfmPlannerConfig::keep_braking_plan`]), rather than from a guided sample.
    pub fn braking_plan_won(&self) -> bool {
        self.brake_won
    }

    /// Whether the last step's plan came from the goal plan
    /// ([`CfmPlannerConfig::goal_plan_speed`]), rather than from a guided sample.
    pub fn goal_plan_won(&self) -> bool {
        self.goal_won
    }

    /// The guided sampler of the last step (model-frame sequences).
    pub fn sampler(&self) -> &GuidedSampler<S, H> {
        &self.sampler
    }

    /// Mode-selective MPPI's working memory: the modes it refined at the last step.
    pub fn modes(&self) -> &ModeSelectiveMppi<H, KS> {
        &self.modes
    }

    /// The scene of the last step.
    pub fn scene(&self) -> &Scene<N> {
        &self.scene
    }

    /// The configuration.
    pub fn config(&self) -> &CfmPlannerConfig {
        &self.cfg
    }

    /// Steps the guided samples plan for a horizon of `h` ([`CfmPlannerConfig::arrival_speed`]).
    fn sample_steps(&self, h: usize) -> usize {
        let v = self.cfg.arrival_speed;
        if v <= 0.0 {
            return h;
        }
        let d = crate::math::lanes::norm(self.scene.goal() - self.scene.robot().pos);
        let steps = libm::ceilf(d / (v * DT));
        // `steps` is finite and ≥ 0 for a finite scene and v > 0; NaN casts to 0.
        (steps as usize).clamp(MIN_SAMPLE_STEPS.min(h), h)
    }

    /// One planning step, stage by stage (the crate docs' diagram); returns the plan's cost.
    /// The stage methods are `#[inline(always)]`: on the Cortex-M7 the step stays one function,
    /// as before it was split (the instruction counts of memory-budget.md moved by < 0.2 %).
    fn plan_inner(&mut self, obs: &Observation<'_>, budget: &mut dyn Budget) -> Result<f32, Error> {
        self.cut = false;
        self.restarted = false;
        self.kept_won = false;
        self.brake_won = false;
        self.goal_won = false;
        let shape = self.observe(obs)?;
        self.generate(&shape, budget)?;
        self.cut = self.sampler.was_cut();
        let state = *self.scene.robot();
        let diverse = self.cfg.refinement == Refinement::ModeSelective && self.cfg.diversity_m > 0.0;
        self.track_candidates(&shape, &state, diverse)?;
        let kept = self.keep_previous(&shape, &state, diverse);
        let braking = self.keep_braking(&shape, &state, diverse);
        let goal = self.keep_goal(&shape, &state, diverse)?;
        let h = shape.h;
        let (winner, plan_cost) = match self.cfg.refinement {
            Refinement::None | Refinement::Joint => self.refine_jointly(h),
            Refinement::ModeSelective => self.refine_modes(h, diverse, budget)?,
        };
        self.remember(&shape, &state, winner, kept, braking, goal)?;
        Ok(plan_cost)
    }

    /// Stage 1, the scene: the observation checked and its humans predicted, the executed
    /// velocity recorded, and the step's sizes.
    #[inline(always)]
    fn observe(&mut self, obs: &Observation<'_>) -> Result<StepShape, Error> {
        let t = self.step;
        self.step += 1;
        self.scene.update(obs)?;
        self.pred.update(&self.scene);
        if t > 0 {
            let v = obs.robot.vel;
            if self.history.is_full() {
                self.history.pop_front();
            }
            // Capacity was just ensured; the robot state is finite (checked by the scene).
            let _ = self.history.push_back(v);
        }
        let cap = H.min(self.field.max_len());
        let nh = self.history.len().min(self.cfg.sampler.history).min(cap.saturating_sub(1));
        let h = self.cfg.horizon.horizon(t, H).min(cap - nh);
        let hs = self.sample_steps(h);
        self.horizon = h;
        let axis = self.axis();
        Ok(StepShape { nh, h, hs, axis, w2m: WorldToModel::new(axis, self.cfg.sampler.guidance.scale) })
    }

    /// Stages 2 and 3, prior and guidance: the history in the model frame, the guidance scene,
    /// the warm start, and the guided samples.
    #[inline(always)]
    fn generate(&mut self, shape: &StepShape, budget: &mut dyn Budget) -> Result<(), Error> {
        let StepShape { nh, hs, axis, w2m, .. } = *shape;
        let len = shape.len();
        // History, oldest first, and the sequence origin (where the robot was nh steps ago).
        let skip = self.history.len() - nh;
        let mut origin = Vec2::zeros();
        for (k, v) in self.history.iter().skip(skip).enumerate() {
            self.hist_model[k] = w2m.apply(*v);
            origin -= v * DT;
        }
        let gscene = GuidanceScene::in_frame(&self.scene, &self.cfg.sampler.guidance, origin, nh, axis)?;

        self.restarted = self.warm_runs_into_humans();
        let start = match self.cfg.warm {
            Some(_) if self.prev_len > 0 && !self.restarted => {
                self.warm[..nh].copy_from_slice(&self.hist_model[..nh]);
                for k in 0..hs {
                    self.warm[nh + k] = w2m.apply(self.shifted_plan(k));
                }
                Start::Warm(&self.warm[..len])
            }
            _ => Start::Cold,
        };
        self.sampler.sample_within(
            &self.field,
            &gscene,
            &self.cfg.sampler,
            &self.hist_model[..nh],
            len,
            start,
            &mut self.rng,
            &mut self.scratch.buf,
            budget,
        )
    }

    /// Step `k` of the previous plan shifted one step for this one: its world-frame
    /// tracked-point velocity `k + 1`, the last one held past its end. Needs `prev_len > 0`.
    #[inline(always)]
    fn shifted_plan(&self, k: usize) -> Vec2 {
        self.prev_world[(k + 1).min(self.prev_len - 1)]
    }

    /// Whether the previous plan has become unsafe under this step's prediction
    /// ([`CfmPlannerConfig::restart_clearance_m`]; always false when that is 0): its
    /// velocities shifted one step ([`CfmPlanner::shifted_plan`]), integrated from the
    /// robot's tracked point, against every human's position at the end of each step. False
    /// without a warm start or a previous plan.
    #[inline(always)]
    fn warm_runs_into_humans(&self) -> bool {
        let d = self.cfg.restart_clearance_m;
        if d <= 0.0 || self.prev_len == 0 || self.cfg.warm.is_none() {
            return false;
        }
        let d2 = d * d;
        let mut p = self.robot.tracked_point(self.scene.robot());
        for k in 0..self.cfg.restart_steps.min(self.prev_len) {
            p += self.shifted_plan(k) * DT;
            let (xs, ys) = self.pred.at(k);
            if xs.iter().zip(ys).any(|(x, y)| (x - p.x) * (x - p.x) + (y - p.y) * (y - p.y) < d2) {
                return true;
            }
        }
        false
    }

    /// The robot's controls for every sample, tracked in closed loop from `state`; a sample
    /// shorter than the horizon holds still after it. With `diverse`, also each sample's key
    /// point for [`select_diverse`].
    #[inline(always)]
    fn track_candidates(&mut self, shape: &StepShape, state: &RobotState, diverse: bool) -> Result<(), Error> {
        let h = shape.h;
        // Whole groups of LANES samples side by side (a vector unit), the rest one by one.
        let grouped = if LANES > 1 { S / LANES * LANES } else { 0 };
        for first in (0..grouped).step_by(LANES.max(1)) {
            self.track_group(first, shape, state, diverse)?;
        }
        for b in grouped..S {
            self.sample_velocities(b, shape, diverse, None)?;
            self.robot.track(state, &self.tmp[..h], &mut self.controls[b][..h])?;
        }
        Ok(())
    }

    /// Sample `b`'s world velocities, the horizon long, into `out` (`None`: the planner's
    /// `tmp`), and with `diverse` its diversity key: where they take the tracked point in the
    /// first `diversity_steps` steps.
    #[inline(always)]
    fn sample_velocities(
        &mut self,
        b: usize,
        shape: &StepShape,
        diverse: bool,
        out: Option<&mut [Vec2; H]>,
    ) -> Result<(), Error> {
        let StepShape { nh, h, hs, w2m, .. } = *shape;
        let out = match out {
            Some(o) => o,
            None => &mut self.tmp,
        };
        let seq = self.sampler.sequence(b).ok_or(Error::Internal)?;
        sample_world(seq, nh, &mut out[..h], &w2m);
        if diverse {
            self.keys[b] = out[..self.cfg.diversity_steps.min(hs)].iter().sum::<Vec2>() * DT;
        }
        Ok(())
    }

    /// [`CfmPlanner::track_candidates`] of samples `first..first + LANES` at once
    /// ([`RobotModel::track_lanes`]: the same controls, bit for bit).
    #[inline(never)]
    fn track_group(&mut self, first: usize, shape: &StepShape, state: &RobotState, diverse: bool) -> Result<(), Error> {
        let h = shape.h;
        let mut world = [[Vec2::zeros(); H]; LANES];
        for (l, w) in world.iter_mut().enumerate() {
            self.sample_velocities(first + l, shape, diverse, Some(w))?;
        }
        let group = self.controls.get_mut(first..first + LANES).ok_or(Error::Internal)?;
        let group: &mut [[Vec2; H]; LANES] = group.try_into().map_err(|_| Error::Internal)?;
        let velocities = world.each_ref().map(|w| &w[..h]);
        let mut controls = group.each_mut().map(|c| &mut c[..h]);
        self.robot.track_lanes(state, &velocities, &mut controls)
    }

    /// Stage 4 without modes: every candidate costed, then the cheapest executed
    /// ([`Refinement::None`]) or one MPPI-weighted mean over all of them
    /// ([`Refinement::Joint`]). Returns the winning candidate and the plan's cost.
    #[inline(always)]
    fn refine_jointly(&mut self, h: usize) -> (usize, f32) {
        let cost = &self.cfg.cost;
        let mut best = (0usize, f32::INFINITY);
        let (controls, costs) = (&self.controls, &mut self.costs);
        cost.for_each_rollout_cost(
            &self.robot,
            &self.pred,
            S,
            |b| &controls[b][..h],
            Vec2::zeros(),
            |b, c| {
                costs[b] = c;
                if c < best.1 {
                    best = (b, c);
                }
            },
        );
        if self.cfg.refinement == Refinement::None || !best.1.is_finite() {
            self.solution[..h].copy_from_slice(&self.controls[best.0][..h]);
            return best;
        }
        let inv_lambda = 1.0 / self.cfg.mppi.lambda;
        let mut wsum = 0.0f32;
        for u in self.solution[..h].iter_mut() {
            *u = Vec2::zeros();
        }
        for b in 0..S {
            if !self.costs[b].is_finite() {
                continue;
            }
            let w = libm::expf(-(self.costs[b] - best.1) * inv_lambda);
            wsum += w;
            for (u, c) in self.solution[..h].iter_mut().zip(&self.controls[b][..h]) {
                *u += c * w;
            }
        }
        let lim = self.robot.limits();
        for u in self.solution[..h].iter_mut() {
            *u = lim.clamp(*u / wsum);
        }
        (best.0, cost.rollout_cost(&self.robot, &self.pred, &self.solution[..h], Vec2::zeros()))
    }

    /// Stages 5 and 4 with modes: the K* modes selected (the lowest selection scores, or
    /// diverse ones), each refined by MPPI, the cheapest executed. Returns the winning
    /// candidate and the plan's cost.
    #[inline(always)]
    fn refine_modes(&mut self, h: usize, diverse: bool, budget: &mut dyn Budget) -> Result<(usize, f32), Error> {
        let cost = &self.cfg.cost;
        let prev_n = self.prev_opt_len.saturating_sub(1);
        let previous = &self.prev_opt[1..1 + prev_n.min(H - 1)];
        let choice = if diverse {
            let (controls, scores) = (&self.controls, &mut self.costs);
            cost.for_each_rollout_cost(
                &self.robot,
                &self.pred,
                S,
                |b| &controls[b][..h],
                Vec2::zeros(),
                |b, c| scores[b] = cost.selection_score_of(c, &controls[b][..h], previous),
            );
            let mut chosen = [0usize; KS];
            let k = self.cfg.modes.min(KS);
            // No finite score at all: refine the first candidate, as LowestK would.
            let n = select_diverse(&self.costs, &self.keys, self.cfg.diversity_m, &mut chosen[..k]).max(1);
            self.modes.refine_chosen_within(
                &self.robot,
                &self.pred,
                cost,
                &self.cfg.mppi,
                &mut self.rng,
                Vec2::zeros(),
                self.controls.as_flattened(),
                H,
                h,
                &chosen[..n],
                budget,
            )?
        } else {
            self.modes.refine_within(
                &self.robot,
                &self.pred,
                cost,
                &self.cfg.mppi,
                &mut self.rng,
                Vec2::zeros(),
                previous,
                self.controls.as_flattened(),
                H,
                h,
                self.cfg.modes,
                budget,
            )?
        };
        self.cut |= self.modes.was_cut();
        let refined = self.modes.refined(choice.slot).ok_or(Error::Internal)?;
        self.solution[..h].copy_from_slice(&refined[..h]);
        Ok((choice.candidate, choice.cost))
    }

    /// Stage 6's memory for the next step: the plan (the next selection score's reference)
    /// and the warm start, from the refined plan or the winning sample. `kept`: the last
    /// candidate held the previous plan ([`CfmPlanner::keep_previous`]); `braking`: the
    /// braking plan's candidate ([`CfmPlanner::keep_braking`]); `goal`: the goal plan's
    /// ([`CfmPlanner::keep_goal`]).
    #[inline(always)]
    fn remember(
        &mut self,
        shape: &StepShape,
        state: &RobotState,
        winner: usize,
        kept: bool,
        braking: Option<usize>,
        goal: Option<usize>,
    ) -> Result<(), Error> {
        let StepShape { nh, h, w2m, .. } = *shape;
        self.prev_opt[..h].copy_from_slice(&self.solution[..h]);
        self.prev_opt_len = h;
        self.kept_won = kept && winner == S - 1;
        self.brake_won = braking == Some(winner);
        self.goal_won = goal == Some(winner);
        match self.cfg.warm {
            Some(WarmSource::Refined) => {
                tracked_velocities(&self.robot, state, &self.solution[..h], &mut self.prev_world[..h]);
            }
            // The braking or the goal plan won: its tracked point's velocities.
            _ if self.brake_won || self.goal_won => {
                tracked_velocities(&self.robot, state, &self.controls[winner][..h], &mut self.prev_world[..h]);
            }
            // The kept plan won: its sample is the last warm start, shifted (each read is
            // ahead of the writes, so in place).
            _ if self.kept_won && self.prev_len > 0 => {
                for k in 0..h {
                    self.prev_world[k] = self.shifted_plan(k);
                }
            }
            _ => {
                let seq = self.sampler.sequence(winner).ok_or(Error::Internal)?;
                sample_world(seq, nh, &mut self.prev_world[..h], &w2m);
            }
        }
        self.prev_len = h;
        Ok(())
    }
}

/// The sizes and model frame of one planning step.
#[derive(Debug, Clone, Copy)]
struct StepShape {
    /// Executed velocities inpainted at the start of every sample.
    nh: usize,
    /// The plan's horizon, steps.
    h: usize,
    /// Planned steps of a sample (≤ `h`: fewer when it is asked to arrive early).
    hs: usize,
    /// The model frame's +x axis, radians (world frame).
    axis: f32,
    /// World to model frame.
    w2m: WorldToModel,
}

impl StepShape {
    /// A sample's length: the history, then the planned steps.
    fn len(&self) -> usize {
        self.nh + self.hs
    }
}

/// The world-frame velocities of model-frame sample `seq` (history `nh` long) into `out`,
/// zero after the sample's end.
fn sample_world(seq: &[Vec2], nh: usize, out: &mut [Vec2], w2m: &WorldToModel) {
    let planned = seq.get(nh..).unwrap_or_default();
    for (k, w) in out.iter_mut().enumerate() {
        *w = planned.get(k).map_or(Vec2::zeros(), |m| w2m.invert(*m));
    }
}

impl<V: VelocityField, const N: usize, const S: usize, const H: usize, const KS: usize, const W: usize> Planner
    for CfmPlanner<V, N, S, H, KS, W>
{
    /// Plans one step. On an error the planner forgets its velocity history and its warm
    /// start (they may hold what caused it, e.g. a finite but absurd velocity that overflowed
    /// the guidance), so the next call starts cold; its seed stream and step count go on.
    fn plan(&mut self, obs: &Observation<'_>) -> Result<Plan<'_>, Error> {
        self.plan_within(obs, &mut Unlimited)
    }

    /// [`Planner::plan`] under `budget`: flow steps, then refinement modes, are cut in the
    /// order [`crate::budget`] documents; with [`Unlimited`] the same bits as `plan`.
    fn plan_within(&mut self, obs: &Observation<'_>, budget: &mut dyn Budget) -> Result<Plan<'_>, Error> {
        let cost = match self.plan_inner(obs, budget) {
            Ok(c) => c,
            Err(e) => {
                self.history.clear();
                self.prev_len = 0;
                self.prev_opt_len = 0;
                return Err(e);
            }
        };
        let seq = &self.solution[..self.horizon];
        Ok(Plan { control: seq[0], sequence: seq, cost })
    }

    fn reset(&mut self, seed: u64) {
        self.rng.reseed(seed);
        self.scene = Scene::empty();
        self.history.clear();
        self.prev_len = 0;
        self.prev_opt_len = 0;
        self.horizon = 0;
        self.step = 0;
        self.cut = false;
        self.restarted = false;
        self.kept_won = false;
        self.brake_won = false;
        self.goal_won = false;
    }

    fn name(&self) -> &'static str {
        match (self.cfg.sampler.generator, self.cfg.refinement) {
            (Generator::Flow, r) => r.planner_name(),
            (Generator::Ddim(_), Refinement::None) => "diff",
            (Generator::Ddim(_), Refinement::Joint) => "diff-mppi",
            (Generator::Ddim(_), Refinement::ModeSelective) => "diff-mppi-star",
        }
    }

    fn last_step_cut(&self) -> bool {
        self.cut
    }

    fn last_step_restarted(&self) -> bool {
        self.restarted
    }

    fn last_step_kept_plan(&self) -> bool {
        self.kept_won
    }

    fn last_step_braking_plan(&self) -> bool {
        self.brake_won
    }

    fn last_step_goal_plan(&self) -> bool {
        self.goal_won
    }

    fn prior_work(&self) -> super::PriorWork {
        let n = S as u32;
        super::PriorWork {
            evaluations: n * self.sampler.flow_steps() as u32,
            guided: n * self.sampler.guided_steps() as u32,
        }
    }

    fn candidates(&self, visit: &mut dyn FnMut(usize, &[Vec2])) {
        for b in 0..S {
            visit(GuidedSampler::<S, H>::block_of(b, self.cfg.sampler.w_safe.len()), &self.controls[b][..self.horizon]);
        }
    }
}
