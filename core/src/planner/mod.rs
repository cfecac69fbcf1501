//! The planner interface: one observation in, one control (and the plan behind it) out.

use crate::{Error, Observation, Vec2, budget::Budget};

/// The result of one planning step. It borrows the planner's own buffers, so producing it
/// allocates nothing.
#[derive(Debug, Clone, Copy)]
pub struct Plan<'a> {
    /// The control to execute now, in the robot model's own units (e.g. (v, ω) for the
    /// unicycle, (a_x, a_y) for the double integrator), already within its limits.
    pub control: Vec2,
    /// The whole planned control sequence; `sequence[0] == control`.
    pub sequence: &'a [Vec2],
    /// The cost of the planned sequence under the planner's cost (lower is better).
    pub cost: f32,
}

/// A receding-horizon planner.
///
/// Contract:
/// - `plan` is called once per control period with the current observation; the planner
///   keeps what it needs between calls (previous solution, control history) and assumes the
///   control it returned was executed.
/// - For the same seed and the same observations it returns the same bits.
/// - It allocates nothing and never panics; on bad input it returns an [`Error`] (the caller
///   should then stop the robot) and its state stays usable.
pub trait Planner {
    /// Plans from `obs` and returns the control to execute.
    ///
    /// # Errors
    /// At least [`Error::InvalidRobotState`] and [`Error::InvalidGoal`] for non-finite input.
    fn plan(&mut self, obs: &Observation<'_>) -> Result<Plan<'_>, Error>;

    /// [`Planner::plan`] under a per-step [`Budget`]: an anytime planner cuts its work when
    /// the budget says so, in the order [`crate::budget`] documents, and still returns a
    /// plan. Planners whose work is fixed (plain MPPI) ignore the budget; that is the
    /// default.
    ///
    /// # Errors
    /// As [`Planner::plan`].
    fn plan_within(&mut self, obs: &Observation<'_>, budget: &mut dyn Budget) -> Result<Plan<'_>, Error> {
        let _ = budget;
        self.plan(obs)
    }

    /// Whether the budget of the last [`Planner::plan_within`] cut any work (a flow step or
    /// a refinement mode); `false` for planners that ignore budgets.
    fn last_step_cut(&self) -> bool {
        false
    }

    /// Forgets everything learnt between calls (start of a new episode) and reseeds.
    fn reset(&mut self, seed: u64);

    /// A short stable name, used on command lines and in results ("mppi", "cfm-mppi-star").
    fn name(&self) -> &'static str;

    /// Visits the candidate control sequences of the last step, each with a group index
    /// (for the CFM planners the guidance block, i.e. the index into `w_safe`). For plots
    /// and diagnostics; planners without candidates visit nothing.
    fn candidates(&self, _visit: &mut dyn FnMut(usize, &[Vec2])) {}

    /// Whether a safety filter after the planner ([`crate::safety::SafetyFiltered`]) replaced
    /// the control of the last step; `false` for planners without one.
    fn last_step_intervened(&self) -> bool {
        false
    }

    /// Whether the last step sampled cold because its warm start ran into the humans'
    /// prediction (`CfmPlannerConfig::restart_clearance_m`); `false` for planners without a
    /// warm start.
    fn last_step_restarted(&self) -> bool {
        false
    }

    /// Whether the last step's plan was the previous step's, kept as a candidate
    /// (`CfmPlannerConfig::keep_previous_plan`) and refined again, rather than a new one;
    /// `false` for planners that do not keep it.
    fn last_step_kept_plan(&self) -> bool {
        false
    }

    /// Whether the last step's plan was the braking plan, kept as a candidate
    /// (`CfmPlannerConfig::keep_braking_plan`) and refined, rather than a guided sample;
    /// `false` for planners that do not keep it.
    fn last_step_braking_plan(&self) -> bool {
        false
    }

    /// Whether the last step's plan was the goal plan, kept as a candidate
    /// (`CfmPlannerConfig::goal_plan_speed`) and refined, rather than a guided sample;
    /// `false` for planners that do not keep it.
    fn last_step_goal_plan(&self) -> bool {
        false
    }

    /// Whether a goal hold after the planner ([`crate::goal_hold::GoalHold`]) replaced the
    /// last step's plan by braking at the goal; `false` for planners without one.
    fn last_step_held_goal(&self) -> bool {
        false
    }

    /// What the generative prior did in the last step ([`PriorWork`]); nothing for planners
    /// without one.
    fn prior_work(&self) -> PriorWork {
        PriorWork::NONE
    }
}

/// The generative prior's work in one planning step: how the flow and diffusion planners
/// compare in cost (the paper's Fig. 7 argument).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PriorWork {
    /// Network evaluations: samples × flow (or DDIM) steps.
    pub evaluations: u32,
    /// Reward-gradient evaluations: samples × guided steps.
    pub guided: u32,
}

impl PriorWork {
    /// No prior.
    pub const NONE: Self = Self { evaluations: 0, guided: 0 };
}

/// Writes, inside an `impl Planner for Wrapper`, the [`Planner`] methods that a wrapper around
/// another planner (in its field `$inner`) passes on unchanged: `name`, `candidates`,
/// `prior_work`, and the listed `bool` reports of the last step (`last_step_cut`, …). The
/// wrappers ([`crate::safety::SafetyFiltered`], [`crate::goal_hold::GoalHold`], the host's
/// anytime budget) write out only the methods they change.
#[macro_export]
macro_rules! forward_to_inner {
    ($inner:ident; $($report:ident),* $(,)?) => {
        fn name(&self) -> &'static str {
            self.$inner.name()
        }
        fn candidates(&self, visit: &mut dyn FnMut(usize, &[$crate::Vec2])) {
            self.$inner.candidates(visit);
        }
        fn prior_work(&self) -> $crate::planner::PriorWork {
            self.$inner.prior_work()
        }
        $(
            fn $report(&self) -> bool {
                self.$inner.$report()
            }
        )*
    };
}

/// A boxed planner is a planner (host builds, e.g. to put a filter after any planner).
#[cfg(feature = "std")]
impl<P: Planner + ?Sized> Planner for std::boxed::Box<P> {
    fn plan(&mut self, obs: &Observation<'_>) -> Result<Plan<'_>, Error> {
        (**self).plan(obs)
    }
    fn plan_within(&mut self, obs: &Observation<'_>, budget: &mut dyn Budget) -> Result<Plan<'_>, Error> {
        (**self).plan_within(obs, budget)
    }
    fn last_step_cut(&self) -> bool {
        (**self).last_step_cut()
    }
    fn reset(&mut self, seed: u64) {
        (**self).reset(seed);
    }
    fn name(&self) -> &'static str {
        (**self).name()
    }
    fn candidates(&self, visit: &mut dyn FnMut(usize, &[Vec2])) {
        (**self).candidates(visit);
    }
    fn last_step_intervened(&self) -> bool {
        (**self).last_step_intervened()
    }
    fn last_step_restarted(&self) -> bool {
        (**self).last_step_restarted()
    }
    fn last_step_kept_plan(&self) -> bool {
        (**self).last_step_kept_plan()
    }
    fn last_step_braking_plan(&self) -> bool {
        (**self).last_step_braking_plan()
    }
    fn last_step_goal_plan(&self) -> bool {
        (**self).last_step_goal_plan()
    }
    fn last_step_held_goal(&self) -> bool {
        (**self).last_step_held_goal()
    }
    fn prior_work(&self) -> PriorWork {
        (**self).prior_work()
    }
}

mod cfm;
mod mppi;

pub use self::cfm::{CfmPlanner, CfmPlannerConfig, FrameAxis, MAX_HISTORY, MIN_SAMPLE_STEPS, Refinement, WarmSource};
/// The tuned values that [`CfmPlannerConfig::tuned`] and [`CfmPlannerConfig::mcu`] write.
pub use self::cfm::{
    DOUBLE_INTEGRATOR_MODE_SELECTIVE_GUIDED_STEPS, DOUBLE_INTEGRATOR_MODE_SELECTIVE_W_SAFE_SCALE,
    MCU_DOUBLE_INTEGRATOR_MODE_SELECTIVE_W_SAFE_SCALE, MCU_UNICYCLE_MODE_SELECTIVE_FLOW_GUIDED_STEPS,
    MCU_UNICYCLE_MODE_SELECTIVE_GOAL_WEIGHT, MODE_SELECTIVE_RESTART_CLEARANCE_M, TUNED_W_SAFE_SCALE,
    UNICYCLE_FLOW_GUIDED_STEPS,
};
pub use self::mppi::{MppiPlanner, MppiPlannerConfig};

use crate::HORIZON;
use crate::prior::{Field, blob::MLP_H128};

/// Plain MPPI in the microcontroller configuration: 16 humans, the 80-step horizon (run it
/// with [`MppiPlannerConfig::mcu`]: 160 samples).
pub type MppiMcu = MppiPlanner<16, HORIZON>;
/// Plain MPPI in the paper configuration: 32 humans, the 80-step horizon, 2,000 samples.
pub type MppiPaper = MppiPlanner<32, HORIZON>;
/// CFM-MPPI* in the microcontroller configuration: 16 humans, 40 samples, 4 modes, and field
/// scratch for the shipped `mlp-h128` at the full horizon.
///
/// Building one in caller-owned storage (no heap; on a microcontroller the slot is a
/// `static`) and planning one step:
///
/// ```
/// use core::mem::MaybeUninit;
/// use flowmppi_core::{Observation, Planner, RobotKind, RobotState, Vec2, prior::Field};
/// use flowmppi_core::planner::{CfmMcu, CfmPlannerConfig, Refinement};
///
/// let kind = RobotKind::Unicycle;
/// let field = Field::from_blob(flowmppi_models::MLP_H128_INT8)?;
/// let cfg = CfmPlannerConfig::mcu(kind, Refinement::ModeSelective); // as the firmware runs it
/// let mut slot = Box::new(MaybeUninit::<CfmMcu>::uninit()); // a `static` on a microcontroller
/// let planner = CfmMcu::new_in(&mut slot, field, kind.model(), cfg, 7)?;
/// let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(6.0, 6.0), humans: &[] };
/// let plan = planner.plan(&obs)?;
/// assert!(plan.control.iter().all(|c| c.is_finite()));
/// assert_eq!(plan.sequence.len(), 80);
/// # Ok::<(), flowmppi_core::Error>(())
/// ```
///
/// Sizes are checked when the type is used: a planner without samples does not compile.
///
/// ```compile_fail
/// use core::mem::MaybeUninit;
/// use flowmppi_core::{RobotKind, prior::Field, planner::{CfmPlanner, CfmPlannerConfig, Refinement}};
/// type NoSamples<'m> = CfmPlanner<Field<'m>, 16, 0, 80, 4, 8192>;
/// let field = Field::from_blob(flowmppi_models::MLP_H128_INT8)?;
/// let cfg = CfmPlannerConfig::reference(RobotKind::Unicycle, Refinement::ModeSelective);
/// let mut slot = Box::new(MaybeUninit::<NoSamples>::uninit());
/// let planner = NoSamples::new_in(&mut slot, field, RobotKind::Unicycle.model(), cfg, 7)?;
/// # Ok::<(), flowmppi_core::Error>(())
/// ```
pub type CfmMcu<'m> = CfmPlanner<Field<'m>, 16, 40, HORIZON, 4, MCU_FIELD_SCRATCH>;
/// Field scratch of [`CfmMcu`] in `f32` words: room for [`MLP_H128`] at the full horizon,
/// rounded up to a power of two. It follows the field's sample group
/// (the MLP kernel's `GROUP`): 8192 (32 KiB) on the Cortex-M7 and wherever the field
/// evaluates 8 samples together, 16384 where AVX or AVX-512 evaluates 16 together (a wider group
/// needs wider buffers, not other bits).
pub const MCU_FIELD_SCRATCH: usize = MLP_H128.scratch_len(HORIZON).next_power_of_two();
/// CFM-MPPI* in the paper configuration: 32 humans, 200 samples, 10 modes.
pub type CfmPaper<'m> = CfmPlanner<Field<'m>, 32, 200, HORIZON, 10, PAPER_FIELD_SCRATCH>;
/// Field scratch of [`CfmPaper`] in `f32` words (128 KiB): room for an AVX-512 build's
/// groups of 32 samples ([`MlpHparams::scratch_len_grouped`](crate::prior::MlpHparams::scratch_len_grouped)),
/// which [`CfmMcu`]'s desktop scratch, sized for groups of 16, is not.
const PAPER_FIELD_SCRATCH: usize = 32768;

/// Cold-start flow times of the microcontroller configuration: 4 Euler steps (the
/// reference's 9 do not fit the Cortex-M7's 48 M-instruction step; `configs/mcu.toml`).
pub const MCU_COLD_SCHEDULE: [f32; 5] = [0.0, 0.5, 0.8, 0.9, 1.0];
/// Warm-start flow times of the microcontroller configuration: 3 Euler steps from τ = 0.8
/// (the reference takes 7).
pub const MCU_WARM_SCHEDULE: [f32; 4] = [0.8, 0.9, 0.95, 1.0];
/// MPPI rollouts per refined mode of [`CfmMcu`] (the paper's 200 do not fit).
pub const MCU_MODE_SAMPLES: usize = 32;
/// Modes K* of [`CfmMcu`].
pub const MCU_MODES: usize = 4;
/// Rollouts per step of plain MPPI on the microcontroller ([`MppiMcu`]; the paper's 2,000
/// do not fit).
pub const MCU_MPPI_SAMPLES: usize = 160;

impl CfmPlannerConfig {
    /// The microcontroller configuration of [`CfmMcu`] (`configs/mcu.toml`, what the firmware
    /// runs; a host test checks that the two agree): [`CfmPlannerConfig::tuned`] with
    /// [`MCU_COLD_SCHEDULE`], [`MCU_WARM_SCHEDULE`], [`MCU_MODES`] modes and
    /// [`MCU_MODE_SAMPLES`] rollouts per mode; for CFM-MPPI\* on the double integrator,
    /// every `w_safe` × 2.5 instead of the paper size's × 4 (every flow step is guided at
    /// this size; results/2026-12-19-mcu-di/); and no warm-start restart
    /// (`restart_clearance_m` 0; results/2026-12-20-mcu-restart/) but for CFM-MPPI\* on the
    /// double integrator, which restarts as the paper size does
    /// ([`MODE_SELECTIVE_RESTART_CLEARANCE_M`]; results/2026-12-24-mcu-restart/).
    ///
    /// CFM-MPPI\* (flow) also keeps its last plan as a candidate
    /// ([`CfmPlannerConfig::keep_previous_plan`]), and on the double integrator guides
    /// every flow step with rewards on the predicted end point (the reference guidance, as
    /// CFM-MPPI's) instead of the tuned default's: chosen per robot on fresh crowd scenes by
    /// a rule fixed before the runs (results/2026-12-20-keep-plan/). On the double
    /// integrator it also keeps a braking plan among its candidates
    /// ([`CfmPlannerConfig::keep_braking_plan`]; results/2026-12-22-brake/). On the unicycle
    /// it guides only the last [`MCU_UNICYCLE_MODE_SELECTIVE_FLOW_GUIDED_STEPS`] flow
    /// steps (results/2026-12-22-mcu-guided-steps/), with the goal guidance weight
    /// [`MCU_UNICYCLE_MODE_SELECTIVE_GOAL_WEIGHT`] (results/2026-12-22-mcu-reach/).
    pub fn mcu(kind: crate::RobotKind, refinement: Refinement) -> Self {
        let mut c = Self::reference(kind, refinement)
            .tune(kind, cfm::MCU_DOUBLE_INTEGRATOR_MODE_SELECTIVE_W_SAFE_SCALE)
            .at_mcu_size();
        if c.sampler.generator == crate::guidance::sampler::Generator::Flow && refinement == Refinement::ModeSelective {
            c.keep_previous_plan = true;
            if kind == crate::RobotKind::DoubleIntegrator {
                let reference = crate::guidance::sampler::SamplerConfig::default();
                c.sampler.flow_reward = reference.flow_reward;
                c.sampler.flow_guided_steps = reference.flow_guided_steps;
                c.keep_braking_plan = true;
                c.restart_clearance_m = cfm::MODE_SELECTIVE_RESTART_CLEARANCE_M;
            } else if kind == crate::RobotKind::Unicycle {
                c.sampler.flow_guided_steps = Some(cfm::MCU_UNICYCLE_MODE_SELECTIVE_FLOW_GUIDED_STEPS);
                c.sampler.goal_weight = cfm::MCU_UNICYCLE_MODE_SELECTIVE_GOAL_WEIGHT;
            }
        }
        c
    }

    /// Diff-MPPI at the microcontroller's size: [`CfmPlannerConfig::tuned_diffusion`] with
    /// the settings [`CfmPlannerConfig::mcu`] changes (the flow schedules unused by DDIM).
    pub fn mcu_diffusion(kind: crate::RobotKind, refinement: Refinement) -> Self {
        Self::tuned_diffusion(kind, refinement).at_mcu_size()
    }

    fn at_mcu_size(self) -> Self {
        let mut c = self;
        c.sampler.cold_schedule = MCU_COLD_SCHEDULE.iter().copied().collect();
        c.sampler.warm_schedule = MCU_WARM_SCHEDULE.iter().copied().collect();
        c.modes = MCU_MODES;
        c.mppi.samples = MCU_MODE_SAMPLES;
        c.restart_clearance_m = 0.0;
        c
    }
}

impl MppiPlannerConfig {
    /// Plain MPPI on the microcontroller ([`MppiMcu`], `configs/mcu.toml`):
    /// [`MppiPlannerConfig::tuned`] with [`MCU_MPPI_SAMPLES`] rollouts.
    pub fn mcu(kind: crate::RobotKind) -> Self {
        let mut c = Self::tuned(kind);
        c.mppi.samples = MCU_MPPI_SAMPLES;
        c
    }
}

// The shipped model fits the paper configuration's scratch (the microcontroller's is sized
// from it).
const _: () = assert!(MLP_H128.scratch_len(HORIZON) <= PAPER_FIELD_SCRATCH);

/// Shifts a plan by one step for the next control period: `seq[t] ← seq[t+1]`, the last
/// entry repeated. The first `len` entries are used; `len == 0` does nothing.
pub fn shift_sequence(seq: &mut [Vec2], len: usize) {
    let len = len.min(seq.len());
    if len == 0 {
        return;
    }
    seq.copy_within(1..len, 0);
}
