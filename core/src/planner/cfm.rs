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
    BlobError, ConfigError, DT, Error, Observation, Robot, RobotKind, RobotModel, RobotState, Scene, Vec2,
    budget::{Budget, Unlimited},
    guidance::reward::{GuidanceScene, WorldToModel},
    guidance::sampler::{DIFFUSION_W_SAFE, DdimConfig, Generator, GuidedSampler, RewardOn, SamplerConfig, Start},
    prior::{Scratch, VelocityField},
    refine::cost::CostParams,
    refine::mppi::{HorizonMode, ModeSelectiveMppi, MppiParams},
    rng::{Gaussian, NormalMethod},
    scene::Prediction,
    select::select_diverse,
};
use core::mem::MaybeUninit;
use heapless::Deque;

/// Most history slots a planner keeps (the sampler uses `SamplerConfig::history` of them).
pub const MAX_HISTORY: usize = 16;

/// What follows sampling.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refinement {
    /// "cfm": the cheapest guided sample.
    None,
    /// "cfm-mppi": one MPPI update over all guided samples.
    Joint,
    /// "cfm-mppi-star": mode-selective MPPI on the `K*` best.
    ModeSelective,
}

impl Refinement {
    /// The planner name for this refinement.
    pub const fn planner_name(self) -> &'static str {
        match self {
            Refinement::None => "cfm",
            Refinement::Joint => "cfm-mppi",
            Refinement::ModeSelective => "cfm-mppi-star",
        }
    }
}

/// Which sequence warm-starts the next step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WarmSource {
    /// The winning CFM sample before refinement (the reference code).
    CfmSample,
    /// The refined plan, converted back to single-integrator velocities (the paper's text).
    Refined,
}

/// Direction of the model frame's +x axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameAxis {
    /// World +x (positions are only translated).
    World,
    /// The robot's heading for the unicycle; for the other models the direction of motion,
    /// or towards the goal when slower than 0.05 m/s. Matches the agent-centric training data.
    Heading,
}

/// Configuration of [`CfmPlanner`].
#[derive(Debug, Clone, PartialEq)]
pub struct CfmPlannerConfig {
    /// Guided sampling.
    pub sampler: SamplerConfig,
    /// Per-mode MPPI (samples per mode, λ, σ); also λ of the joint update.
    pub mppi: MppiParams,
    /// MPPI costs and the selection score.
    pub cost: CostParams,
    /// Horizon rule.
    pub horizon: HorizonMode,
    /// What follows sampling.
    pub refinement: Refinement,
    /// Warm-start source; `None` samples cold at every step.
    pub warm: Option<WarmSource>,
    /// Model-frame axis.
    pub axis: FrameAxis,
    /// K*: how many of the best candidates mode-selective MPPI refines (10). The planner
    /// refines `min(modes, KS)`; only [`Refinement::ModeSelective`] reads it.
    pub modes: usize,
    /// Average speed (m/s) at which the guided samples are asked to reach the goal; 0 asks
    /// them to arrive at the end of the horizon (the reference). With a speed `v`, a goal `d`
    /// metres away is sampled over `⌈d/(v·dt)⌉` steps (at least [`MIN_SAMPLE_STEPS`], at most
    /// the horizon) and the rest of the horizon holds still, so that a plan keeps slack
    /// before a shrinking horizon's end instead of arriving just in time.
    pub arrival_speed: f32,
    /// Mode-selective MPPI takes its `K*` modes greedily by score but at least this far apart
    /// (metres, at the key point below; [`crate::select::select_diverse`]); 0 takes the `K*`
    /// lowest scores (the reference).
    pub diversity_m: f32,
    /// The key point of a candidate for [`CfmPlannerConfig::diversity_m`]: where its sample
    /// puts the robot after this many steps (20 = 2 s, or the sample's end if sooner).
    pub diversity_steps: usize,
    /// An adaptive warm start: when the previous plan, shifted one step and rolled out as
    /// velocities of the robot's tracked point from where it is now, comes closer than this
    /// (metres, centre to centre, world frame) to any human's constant-velocity prediction
    /// within its first [`CfmPlannerConfig::restart_steps`] steps, the step samples cold (the
    /// cold schedule from noise), as at an episode's first step. 0 never restarts (the
    /// reference). Only read with a warm start.
    pub restart_clearance_m: f32,
    /// Steps of the previous plan that [`CfmPlannerConfig::restart_clearance_m`] checks
    /// (20 = 2 s; fewer when the plan is shorter).
    pub restart_steps: usize,
    /// Keep the last plan in the running: from the second step on, the previous step's plan
    /// (its refined controls, shifted one step, the last one held past its end) takes the
    /// place of the last guided candidate before costing and selection, so that a plan the
    /// new observation still finds good can win again instead of being lost to this step's
    /// draws (the classic MPC warm start, beside the flow's). Its selection score has no
    /// distance to the previous optimum; its diversity key is where its controls put the
    /// tracked point. When it wins, the next step's warm start is the last one shifted. It
    /// is kept after a warm-start restart too (the costs judge it). With `S = 1` it is the
    /// only candidate from the second step on. `false` (the reference) samples every
    /// candidate.
    pub keep_previous_plan: bool,
    /// Keep a way to stop in the running: at every step a braking plan (the robot's
    /// [`brake`](crate::robot::RobotModel::brake) control at each step, rolled out from where
    /// it is: for the velocity-controlled models standing still, for the double integrator
    /// the hardest deceleration to rest the limits allow) takes the place of a guided
    /// candidate before costing and selection: the last one, or the one before it with
    /// [`CfmPlannerConfig::keep_previous_plan`] (none with `S = 1` then; with `S = 1` alone it
    /// is the only candidate, so every plan is a refined stop). The costs judge it
    /// like any candidate, and mode-selective MPPI may refine it; its diversity key is where
    /// its controls put the tracked point. When it wins, the next step's warm start is its
    /// tracked point's velocities. `false` (the reference) samples every candidate.
    pub keep_braking_plan: bool,
    /// Keep the straight way to the goal in the running: when positive, at every step a goal
    /// plan takes the place of a guided candidate before costing and selection (the one
    /// before the braking plan's and the kept plan's places, when those are on; none when
    /// `S` leaves no place). Its tracked point heads straight for the goal (world frame) at
    /// this speed (m/s), slows to land on it, then holds still; the robot tracks it in closed
    /// loop ([`crate::robot::RobotModel::track`]) from where it is. The costs judge it like any
    /// candidate, and mode-selective MPPI may refine it; its diversity key is where its
    /// controls put the tracked point. When it wins, the next step's warm start is its
    /// tracked point's velocities. 0 (the reference) samples every candidate.
    pub goal_plan_speed: f32,
    /// How the planner's Gaussian draws (the prior's initial noise, the refinement's
    /// perturbations) are made ([`NormalMethod::Polar`] in the reference and every shipped
    /// configuration).
    pub normals: NormalMethod,
}

/// How many of the last flow steps the tuned unicycle default guides
/// ([`SamplerConfig::flow_guided_steps`]; `configs/default.toml`).
pub const UNICYCLE_FLOW_GUIDED_STEPS: usize = 4;

/// How many of the last flow steps the tuned default of CFM-MPPI\* on the double integrator
/// guides (`[planner.cfm-mppi-star.robot.double-integrator.sampler]` of `configs/default.toml`).
pub const DOUBLE_INTEGRATOR_MODE_SELECTIVE_GUIDED_STEPS: usize = 5;

/// The `w_safe` multiplier of the tuned default ([`CfmPlannerConfig::tuned`]): every planner
/// but CFM-MPPI\* on the double integrator, which takes
/// [`DOUBLE_INTEGRATOR_MODE_SELECTIVE_W_SAFE_SCALE`].
pub const TUNED_W_SAFE_SCALE: f32 = 2.5;

/// The `w_safe` multiplier of CFM-MPPI\*'s tuned default on the double integrator.
pub const DOUBLE_INTEGRATOR_MODE_SELECTIVE_W_SAFE_SCALE: f32 = 4.0;

/// The `w_safe` multiplier of the microcontroller's CFM-MPPI\* on the double integrator
/// ([`CfmPlannerConfig::mcu`], `configs/mcu.toml`): with its 3–4 flow steps every step is
/// guided, and × 4 made it too cautious (results/2026-12-19-mcu-di/).
pub const MCU_DOUBLE_INTEGRATOR_MODE_SELECTIVE_W_SAFE_SCALE: f32 = 2.5;

/// How many of the last flow steps the microcontroller's CFM-MPPI\* guides on the unicycle
/// ([`CfmPlannerConfig::mcu`], `configs/mcu.toml`): 2 of its 3 warm (4 cold) steps, where the
/// paper size's [`UNICYCLE_FLOW_GUIDED_STEPS`] would guide them all. 2 collisions in 1,200
/// fresh crowd episodes against 9, mean reach 0.35 against 0.24 m, chosen by a rule fixed
/// before the runs (results/2026-12-22-mcu-guided-steps/).
pub const MCU_UNICYCLE_MODE_SELECTIVE_FLOW_GUIDED_STEPS: usize = 2;

/// The sampler's goal guidance weight of the microcontroller's CFM-MPPI\* on the unicycle
/// ([`CfmPlannerConfig::mcu`], `configs/mcu.toml`): twice the tuned default's 0.3. 5
/// collisions in 1,200 fresh crowd episodes against 10, mean reach 0.25 against 0.31 m, chosen
/// by a rule fixed before the runs (results/2026-12-22-mcu-reach/).
pub const MCU_UNICYCLE_MODE_SELECTIVE_GOAL_WEIGHT: f32 = 0.6;

/// CFM-MPPI\*'s tuned warm-start restart clearance, metres
/// ([`CfmPlannerConfig::restart_clearance_m`], `[planner.cfm-mppi-star.warm]` of
/// `configs/default.toml`; results/2026-12-20-warm-strength/). Not at the microcontroller's
/// size, where it was not measured.
pub const MODE_SELECTIVE_RESTART_CLEARANCE_M: f32 = 0.5;

/// Fewest steps a sample plans when [`CfmPlannerConfig::arrival_speed`] shortens it (the
/// training windows are at least 10 steps long).
pub const MIN_SAMPLE_STEPS: usize = 10;

impl CfmPlannerConfig {
    /// The reference configuration for `kind` and `refinement`: reference sampler, 200
    /// perturbations per mode, λ = 0.1, σ per model, shrinking 80-step horizon, warm start
    /// from the CFM sample, heading-aligned frame, and none of our levers (arrival speed,
    /// diverse modes, proximity cap) switched on. The `flowmppi` command's tuned default is
    /// `configs/default.toml`, written over this.
    pub fn reference(kind: RobotKind, refinement: Refinement) -> Self {
        Self {
            sampler: SamplerConfig::default(),
            mppi: MppiParams { samples: 200, sigma: MppiParams::sigma_for(kind), ..MppiParams::default() },
            cost: CostParams::default(),
            horizon: HorizonMode::Shrinking { episode_steps: crate::HORIZON },
            refinement,
            warm: Some(WarmSource::CfmSample),
            axis: FrameAxis::Heading,
            modes: 10,
            arrival_speed: 0.0,
            diversity_m: 0.0,
            diversity_steps: 20,
            restart_clearance_m: 0.0,
            restart_steps: 20,
            keep_previous_plan: false,
            keep_braking_plan: false,
            goal_plan_speed: 0.0,
            normals: NormalMethod::Polar,
        }
    }

    /// The tuned default for `kind` and `refinement`: the `flowmppi` command's built-in
    /// default (`configs/default.toml`, chosen on held-out crowd scenes; a host test checks
    /// that the two agree), written over [`CfmPlannerConfig::reference`]:
    /// every `w_safe` × [`TUNED_W_SAFE_SCALE`], sampler goal weight 0.3, arrival speed
    /// 1.2 m/s, modes at least 1 m apart, MPPI goal and terminal weights 1.2, proximity cap
    /// 10⁴, and for the double integrator a 0.6 m proximity radius
    /// ([`CostParams::tuned_for`]). The flow's guidance (not DDIM's, which has its own keys):
    /// - unicycle: rewards on the current sequence, only the last
    ///   [`UNICYCLE_FLOW_GUIDED_STEPS`] steps guided;
    /// - double integrator, mode-selective refinement (CFM-MPPI\*): the same with the last
    ///   [`DOUBLE_INTEGRATOR_MODE_SELECTIVE_GUIDED_STEPS`] steps and every `w_safe` ×
    ///   [`DOUBLE_INTEGRATOR_MODE_SELECTIVE_W_SAFE_SCALE`] instead;
    /// - double integrator, CFM and CFM-MPPI: the reference guidance.
    ///
    /// CFM-MPPI\* (flow) also restarts cold when its warm start runs into a human's
    /// prediction ([`MODE_SELECTIVE_RESTART_CLEARANCE_M`]), and on the unicycle keeps its
    /// last plan as a candidate ([`CfmPlannerConfig::keep_previous_plan`]).
    pub fn tuned(kind: RobotKind, refinement: Refinement) -> Self {
        Self::reference(kind, refinement).tune(kind, DOUBLE_INTEGRATOR_MODE_SELECTIVE_W_SAFE_SCALE)
    }

    /// The tuned settings of [`CfmPlannerConfig::tuned`] written over `self`: every `w_safe`
    /// scaled (by `di_mode_selective_w_scale` for CFM-MPPI\* on the double integrator), and
    /// the rest replaced.
    pub(crate) fn tune(mut self, kind: RobotKind, di_mode_selective_w_scale: f32) -> Self {
        let flow = self.sampler.generator == Generator::Flow;
        // CFM-MPPI* on the double integrator: its own guided steps and safety scale.
        let di_mode_selective =
            kind == RobotKind::DoubleIntegrator && flow && self.refinement == Refinement::ModeSelective;
        let guidance = match kind {
            RobotKind::Unicycle if flow => Some(UNICYCLE_FLOW_GUIDED_STEPS),
            RobotKind::DoubleIntegrator if di_mode_selective => Some(DOUBLE_INTEGRATOR_MODE_SELECTIVE_GUIDED_STEPS),
            _ => None,
        };
        let w_scale = if di_mode_selective { di_mode_selective_w_scale } else { TUNED_W_SAFE_SCALE };
        for w in self.sampler.w_safe.iter_mut() {
            *w *= w_scale;
        }
        self.sampler.goal_weight = 0.3;
        self.arrival_speed = 1.2;
        self.diversity_m = 1.0;
        self.cost = CostParams::tuned_for(kind);
        self.cost.goal_weight = 1.2;
        self.cost.terminal_weight = 1.2;
        if let Some(steps) = guidance {
            self.sampler.flow_reward = RewardOn::Noisy;
            self.sampler.flow_guided_steps = Some(steps);
        }
        if flow && self.refinement == Refinement::ModeSelective {
            self.restart_clearance_m = MODE_SELECTIVE_RESTART_CLEARANCE_M;
            // results/2026-12-20-keep-plan/: landed on the unicycle, not on the double
            // integrator, at the paper size.
            self.keep_previous_plan = kind == RobotKind::Unicycle;
        }
        self
    }

    /// This configuration with the diffusion baselines' prior (reference §7): DDIM
    /// ([`DdimConfig::default`]: 50 steps, the last 10 guided, rewards on the noisy sequence),
    /// the safety weights [`DIFFUSION_W_SAFE`], and no warm start. Needs a diffusion model.
    pub fn diffusion(mut self) -> Self {
        self.sampler.generator = Generator::Ddim(DdimConfig::default());
        self.sampler.w_safe = DIFFUSION_W_SAFE.iter().copied().collect();
        self.warm = None;
        self
    }

    /// Diff-MPPI in the reference configuration: [`CfmPlannerConfig::reference`] with
    /// [`CfmPlannerConfig::diffusion`] (`configs/reference.toml`'s `[planner.diff-mppi*]`).
    pub fn reference_diffusion(kind: RobotKind, refinement: Refinement) -> Self {
        Self::reference(kind, refinement).diffusion()
    }

    /// Diff-MPPI in the tuned default: the diffusion reference with the tuned settings of
    /// [`CfmPlannerConfig::tuned`] written over it (so `w_safe` = [`DIFFUSION_W_SAFE`] × 2.5).
    pub fn tuned_diffusion(kind: RobotKind, refinement: Refinement) -> Self {
        Self::reference_diffusion(kind, refinement).tune(kind, DOUBLE_INTEGRATOR_MODE_SELECTIVE_W_SAFE_SCALE)
    }

    /// Checks every field (sampler, per-mode MPPI, costs, horizon, K*).
    ///
    /// # Errors
    /// The first field out of range; an MPPI field's [`ConfigError::field`] is relative to
    /// the `refine` section.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.sampler.validate()?;
        if self.sampler.history > MAX_HISTORY {
            return Err(ConfigError::History);
        }
        self.mppi.validate()?;
        self.cost.validate()?;
        self.horizon.validate()?;
        if self.modes == 0 {
            return Err(ConfigError::Modes);
        }
        if !(self.arrival_speed.is_finite() && self.arrival_speed >= 0.0) {
            return Err(ConfigError::ArrivalSpeed);
        }
        if !(self.diversity_m.is_finite() && self.diversity_m >= 0.0) {
            return Err(ConfigError::Diversity);
        }
        if self.diversity_steps == 0 {
            return Err(ConfigError::DiversitySteps);
        }
        if !(self.restart_clearance_m.is_finite() && self.restart_clearance_m >= 0.0) {
            return Err(ConfigError::RestartClearance);
        }
        if self.restart_steps == 0 {
            return Err(ConfigError::RestartSteps);
        }
        if !(self.goal_plan_speed.is_finite() && self.goal_plan_speed >= 0.0) {
            return Err(ConfigError::GoalPlanSpeed);
        }
        if matches!(self.sampler.generator, Generator::Ddim(_)) && self.warm.is_some() {
            return Err(ConfigError::DdimWarmStart);
        }
        Ok(())
    }
}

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
        let StepShape { nh, h, hs, w2m, .. } = *shape;
        let key_steps = self.cfg.diversity_steps.min(hs);
        for b in 0..S {
            let seq = self.sampler.sequence(b).ok_or(Error::Internal)?;
            sample_world(seq, nh, &mut self.tmp[..h], &w2m);
            self.robot.track(state, &self.tmp[..h], &mut self.controls[b][..h])?;
            if diverse {
                self.keys[b] = self.tmp[..key_steps].iter().sum::<Vec2>() * DT;
            }
        }
        Ok(())
    }

    /// Stage 3's last part, [`CfmPlannerConfig::keep_previous_plan`]: the previous plan's
    /// controls shifted one step into the last candidate's place (its key point rolled out
    /// from `state` with `diverse`). Returns whether it did: only when on and there is a
    /// previous plan.
    #[inline(always)]
    fn keep_previous(&mut self, shape: &StepShape, state: &RobotState, diverse: bool) -> bool {
        if !self.cfg.keep_previous_plan || self.prev_opt_len == 0 {
            return false;
        }
        let StepShape { h, hs, .. } = *shape;
        let last = self.prev_opt_len - 1;
        let kept = &mut self.controls[S - 1];
        for (k, u) in kept[..h].iter_mut().enumerate() {
            *u = self.prev_opt[(k + 1).min(last)];
        }
        if diverse {
            self.keys[S - 1] = key_point(&self.robot, state, &kept[..self.cfg.diversity_steps.min(hs)]);
        }
        true
    }

    /// Stage 3's very last part, [`CfmPlannerConfig::keep_braking_plan`]: the braking plan,
    /// rolled out from `state`, into its candidate's place (its key point too with
    /// `diverse`). Returns that place: none when off, or when the kept plan holds the only one.
    #[inline(always)]
    fn keep_braking(&mut self, shape: &StepShape, state: &RobotState, diverse: bool) -> Option<usize> {
        if !self.cfg.keep_braking_plan {
            return None;
        }
        let slot = S.checked_sub(1 + usize::from(self.cfg.keep_previous_plan))?;
        let StepShape { h, hs, .. } = *shape;
        let braking = &mut self.controls[slot];
        let mut s = *state;
        for u in braking[..h].iter_mut() {
            *u = self.robot.brake(&s);
            s = self.robot.step(&s, *u);
        }
        if diverse {
            self.keys[slot] = key_point(&self.robot, state, &braking[..self.cfg.diversity_steps.min(hs)]);
        }
        Some(slot)
    }

    /// Stage 3's goal part, [`CfmPlannerConfig::goal_plan_speed`]: the goal plan, tracked
    /// from `state`, into its candidate's place (its key point too with `diverse`). Returns
    /// that place: none when off, or when the kept and braking plans hold every place.
    #[inline(always)]
    fn keep_goal(&mut self, shape: &StepShape, state: &RobotState, diverse: bool) -> Result<Option<usize>, Error> {
        let speed = self.cfg.goal_plan_speed;
        if speed <= 0.0 {
            return Ok(None);
        }
        let taken = 1 + usize::from(self.cfg.keep_previous_plan) + usize::from(self.cfg.keep_braking_plan);
        let Some(slot) = S.checked_sub(taken) else {
            return Ok(None);
        };
        let StepShape { h, hs, .. } = *shape;
        let goal = self.scene.goal();
        let mut p = self.robot.tracked_point(state);
        let stride = speed * DT;
        for v in self.tmp[..h].iter_mut() {
            let r = goal - p;
            let d = crate::math::lanes::norm(r);
            // Full speed, then the last bit exactly onto the goal, then still.
            *v = if d > stride { r * (speed / d) } else { r / DT };
            p += *v * DT;
        }
        self.robot.track(state, &self.tmp[..h], &mut self.controls[slot][..h])?;
        if diverse {
            self.keys[slot] = key_point(&self.robot, state, &self.controls[slot][..self.cfg.diversity_steps.min(hs)]);
        }
        Ok(Some(slot))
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

/// A candidate's diversity key from its controls: where they move `robot`'s tracked point
/// from `state` (metres, world frame), for the candidates that are not guided samples.
#[inline(always)]
fn key_point(robot: &Robot, state: &RobotState, controls: &[Vec2]) -> Vec2 {
    let mut s = *state;
    for u in controls {
        s = robot.step(&s, *u);
    }
    robot.tracked_point(&s) - robot.tracked_point(state)
}

/// The world-frame velocities (m/s) of `robot`'s tracked point under `controls` from
/// `state`, one per control, into `out` (as long as `controls`).
#[inline(always)]
fn tracked_velocities(robot: &Robot, state: &RobotState, controls: &[Vec2], out: &mut [Vec2]) {
    let mut s = *state;
    let mut p = robot.tracked_point(&s);
    for (u, v) in controls.iter().zip(out.iter_mut()) {
        s = robot.step(&s, *u);
        let q = robot.tracked_point(&s);
        *v = (q - p) / DT;
        p = q;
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
