//! Holding the goal: a robot that has arrived stands still instead of dithering around it.
//!
//! A sampling planner never settles at its goal: the costs are flat there, so every step
//! executes the first control of a noisy best sample. In long receding-horizon episodes the
//! microcontroller planner (`configs/mcu.toml`, 32 × 4 samples) drives on at about 0.5 m/s
//! after it arrives, turning at its limits, and the paper-size planner at about 0.1 m/s.
//!
//! [`GoalHold`] runs after a planner (and before a [`crate::safety::SafetyFiltered`], when both
//! are used). At every step it asks (world frame, metres):
//! - **arrived:** braking now ([`RobotModel::brake`] at every step of the look-ahead) brings
//!   the robot's centre to rest within `radius_m` of the goal (for the velocity-controlled
//!   models that is where it stands; the double integrator needs its braking distance), and
//! - **clear:** while braking and then standing, its centre stays at least `clearance_m` from
//!   every observed human predicted at constant velocity, at every step `1..=lookahead_steps`.
//!
//! When both hold, it executes the brake and returns the braking sequence; otherwise it
//! returns the planner's plan unchanged, bit for bit. The planner itself runs at every step
//! either way, so that its own state (warm start, the shrinking horizon's step count) follows
//! the episode as without the hold. A human who walks towards the standing robot makes the
//! check fail a look-ahead before they would come within `clearance_m`, and the planner takes
//! over. A human with a non-finite position is ignored (nothing is known of them, as the scene
//! drops them); one with a non-finite velocity is taken to stand where they are (the scene's
//! rule). A non-finite robot state or goal never holds: the planner's error passes on.
//!
//! Off (`radius_m = 0`) in the reference and in every shipped configuration. Cost: one
//! braking rollout of `lookahead_steps` steps against the observed humans per step, and
//! `8·H` bytes of sequence beside the planner (640 B at `H = 80`).
//!
//! ```
//! use flowmppi_core::goal_hold::{GoalHold, GoalHoldConfig};
//! use flowmppi_core::planner::{MppiPlanner, MppiPlannerConfig};
//! use flowmppi_core::{Observation, Planner, RobotKind, RobotState, Vec2};
//!
//! let kind = RobotKind::Unicycle;
//! let robot = kind.model();
//! let mppi = MppiPlanner::<8, 40>::new(robot, MppiPlannerConfig::tuned(kind), 1);
//! let cfg = GoalHoldConfig { radius_m: 0.05, ..GoalHoldConfig::default() };
//! let mut planner = GoalHold::<_, 40>::new(mppi, robot, cfg)?;
//! // 1 cm from the goal, nobody near: brake and stand.
//! let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(0.01, 0.0), humans: &[] };
//! let control = planner.plan(&obs)?.control;
//! assert!(planner.last_step_held_goal() && control == Vec2::zeros());
//! # Ok::<(), flowmppi_core::Error>(())
//! ```

use crate::budget::{Budget, Unlimited};
use crate::planner::{Plan, Planner};
use crate::{ConfigError, Error, Human, Observation, Robot, RobotModel, RobotState, Vec2};

/// Longest look-ahead the hold accepts, steps (5 s).
pub const MAX_LOOKAHEAD: usize = 50;

/// Settings of [`GoalHold`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalHoldConfig {
    /// The robot holds when braking brings its centre to rest within this distance of the
    /// goal, m (0: never, the reference).
    pub radius_m: f32,
    /// Distance the braking and standing robot's centre must keep from every predicted human
    /// centre, m (the protocol's collision radius is 0.5 m).
    pub clearance_m: f32,
    /// How far ahead the rest point and the clearance are checked, steps of [`crate::DT`].
    pub lookahead_steps: usize,
}

impl Default for GoalHoldConfig {
    /// Off, with the settings it has when a radius is given: 0.6 m from everyone, 2 s ahead.
    fn default() -> Self {
        Self { radius_m: 0.0, clearance_m: 0.6, lookahead_steps: 20 }
    }
}

impl GoalHoldConfig {
    /// Whether the hold ever acts (`radius_m > 0`).
    pub fn is_on(&self) -> bool {
        self.radius_m > 0.0
    }

    /// Checks every field: the radius and the clearance finite and ≥ 0, the look-ahead 1 to
    /// [`MAX_LOOKAHEAD`] steps.
    ///
    /// # Errors
    /// The first field out of range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.radius_m.is_finite() && self.radius_m >= 0.0) {
            return Err(ConfigError::GoalHoldRadius);
        }
        if !(self.clearance_m.is_finite() && self.clearance_m >= 0.0) {
            return Err(ConfigError::GoalHoldClearance);
        }
        if self.lookahead_steps == 0 || self.lookahead_steps > MAX_LOOKAHEAD {
            return Err(ConfigError::GoalHoldLookahead);
        }
        Ok(())
    }

    /// Whether the robot in `obs` holds: see the module docs. `false` when off or when the
    /// robot state or the goal is not finite.
    pub fn holds(&self, robot: &Robot, obs: &Observation<'_>) -> bool {
        if !self.is_on() || !finite_state(&obs.robot) || !obs.goal.iter().all(|c| c.is_finite()) {
            return false;
        }
        let mut x = obs.robot;
        for k in 1..=self.lookahead_steps {
            x = robot.step(&x, robot.brake(&x));
            if obs.humans.iter().any(|h| too_close(h, k, x.pos, self.clearance_m)) {
                return false;
            }
        }
        // `<=` is false for a NaN distance (a state that the braking rollout made non-finite).
        crate::math::lanes::norm(x.pos - obs.goal) <= self.radius_m
    }
}

fn finite_state(s: &RobotState) -> bool {
    s.pos.iter().chain(s.vel.iter()).all(|c| c.is_finite()) && s.heading.is_finite()
}

/// Whether human `h`, predicted `k` steps ahead, is within `clearance` of `pos` (a human
/// with a non-finite velocity stands; one with a non-finite position is ignored).
fn too_close(h: &Human, k: usize, pos: Vec2, clearance: f32) -> bool {
    let at = if h.vel.iter().all(|c| c.is_finite()) { h.predict(k) } else { h.pos };
    // NaN (a non-finite position) compares false: ignored.
    crate::math::lanes::norm(pos - at) < clearance
}

/// The hold's own state after a planner, for a caller that keeps the planner elsewhere (the
/// C API keeps it beside the planner in the caller's storage). [`GoalHold`] is a planner and
/// this stage; [`GoalHoldStage::apply`] is the whole of the hold.
pub struct GoalHoldStage<const H: usize> {
    robot: Robot,
    cfg: GoalHoldConfig,
    seq: [Vec2; H],
    held_steps: u32,
    last_held: bool,
}

impl<const H: usize> GoalHoldStage<H> {
    /// The hold of `robot` (the model the planner plans for) with `cfg`.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for settings out of range.
    pub fn new(robot: Robot, cfg: GoalHoldConfig) -> Result<Self, Error> {
        cfg.validate()?;
        Ok(Self { robot, cfg, seq: [Vec2::zeros(); H], held_steps: 0, last_held: false })
    }

    /// The settings.
    pub fn config(&self) -> &GoalHoldConfig {
        &self.cfg
    }

    /// Steps since the last reset at which the robot held its goal.
    pub fn held_steps(&self) -> u32 {
        self.held_steps
    }

    /// Whether the last [`GoalHoldStage::apply`] held the goal.
    pub fn last_step_held_goal(&self) -> bool {
        self.last_held
    }

    /// The hold's answer to `obs`, given what the planner made of it (`planned`, its plan or
    /// its error): the planner's plan bit for bit, or, when [`GoalHoldConfig::holds`], the
    /// brake and the braking sequence (as long as the planner's sequence, `1..=H` entries,
    /// the planner's cost). An error passes on (the caller brakes). Call it once per step.
    pub fn apply<'a>(&'a mut self, obs: &Observation<'_>, planned: Result<Plan<'a>, Error>) -> Result<Plan<'a>, Error> {
        self.last_held = false;
        let plan = planned?;
        if !self.cfg.holds(&self.robot, obs) {
            return Ok(plan);
        }
        let len = plan.sequence.len().max(1).min(H);
        let cost = plan.cost;
        let mut x = obs.robot;
        for u in self.seq[..len].iter_mut() {
            *u = self.robot.brake(&x);
            x = self.robot.step(&x, *u);
        }
        self.last_held = true;
        self.held_steps = self.held_steps.saturating_add(1);
        let control = self.seq.first().copied().unwrap_or_else(|| self.robot.brake(&obs.robot));
        Ok(Plan { control, sequence: &self.seq[..len], cost })
    }

    /// Forgets the counts (a new episode).
    pub fn reset(&mut self) {
        self.held_steps = 0;
        self.last_held = false;
    }
}

/// A planner followed by the goal hold: `plan` returns the planner's plan, or, when the robot
/// has arrived and standing is clear ([`GoalHoldConfig::holds`]), the brake and the braking
/// sequence (`H` entries at most, as long as the planner's sequence).
pub struct GoalHold<P, const H: usize> {
    inner: P,
    stage: GoalHoldStage<H>,
}

impl<P: Planner, const H: usize> GoalHold<P, H> {
    /// `inner`, driving `robot` (the model it plans for), followed by the hold.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] for settings out of range.
    pub fn new(inner: P, robot: Robot, cfg: GoalHoldConfig) -> Result<Self, Error> {
        Ok(Self { inner, stage: GoalHoldStage::new(robot, cfg)? })
    }

    /// The planner inside.
    pub fn inner(&self) -> &P {
        &self.inner
    }

    /// The settings.
    pub fn config(&self) -> &GoalHoldConfig {
        self.stage.config()
    }

    /// Steps since the last reset at which the robot held its goal.
    pub fn held_steps(&self) -> u32 {
        self.stage.held_steps()
    }
}

impl<P: Planner, const H: usize> Planner for GoalHold<P, H> {
    /// The planner's plan, or the hold; an error of the planner passes on (the caller brakes).
    fn plan(&mut self, obs: &Observation<'_>) -> Result<Plan<'_>, Error> {
        self.plan_within(obs, &mut Unlimited)
    }

    /// [`GoalHold::plan`], the planner under `budget` (the check itself is not cut).
    fn plan_within(&mut self, obs: &Observation<'_>, budget: &mut dyn Budget) -> Result<Plan<'_>, Error> {
        let planned = self.inner.plan_within(obs, budget);
        self.stage.apply(obs, planned)
    }

    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
        self.stage.reset();
    }

    crate::forward_to_inner!(inner; last_step_cut, last_step_intervened, last_step_restarted,
        last_step_kept_plan, last_step_braking_plan, last_step_goal_plan);

    fn last_step_held_goal(&self) -> bool {
        self.stage.last_step_held_goal()
    }
}
