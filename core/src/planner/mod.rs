//! The planner interface: one observation in, one control (and the plan behind it) out.

use crate::{Error, Observation, Vec2};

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
}

/// A boxed planner is a planner (host builds, e.g. to put a filter after any planner).
#[cfg(feature = "std")]
impl<P: Planner + ?Sized> Planner for std::boxed::Box<P> {
    fn plan(&mut self, obs: &Observation<'_>) -> Result<Plan<'_>, Error> {
        (**self).plan(obs)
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
}

mod cfm;
mod mppi;

pub use self::cfm::{CfmPlanner, CfmPlannerConfig, FrameAxis, MAX_HISTORY, MIN_SAMPLE_STEPS, Refinement, WarmSource};
pub use self::mppi::{MppiPlanner, MppiPlannerConfig};

/// Shifts a plan by one step for the next control period: `seq[t] ← seq[t+1]`, the last
/// entry repeated. The first `len` entries are used; `len == 0` does nothing.
pub fn shift_sequence(seq: &mut [Vec2], len: usize) {
    let len = len.min(seq.len());
    if len == 0 {
        return;
    }
    seq.copy_within(1..len, 0);
}
