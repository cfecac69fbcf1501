//! The CFM planners' configuration ([`CfmPlannerConfig`]): the reference values, the tuned
//! default written over them, and the checks.

use crate::{
    ConfigError, RobotKind,
    guidance::sampler::{DIFFUSION_W_SAFE, DdimConfig, Generator, RewardOn, SamplerConfig},
    refine::cost::CostParams,
    refine::mppi::{HorizonMode, MppiParams},
    rng::NormalMethod,
};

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

/// Configuration of [`CfmPlanner`](super::CfmPlanner).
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
/// `configs/default.toml`; results/2026-12-20-warm-strength/). At the microcontroller's size
/// only on the double integrator (results/2026-12-20-mcu-restart/,
/// results/2026-12-24-mcu-restart/).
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
