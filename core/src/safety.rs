//! The last-resort safety filter: it runs after a planner and checks the control about to be
//! executed against the humans, predicted at constant velocity, before it reaches the motors.
//!
//! The check (a backup-policy test, world frame, metres): execute the control for one step,
//! then brake ([`RobotModel::brake`]) for the rest of the look-ahead; the control is **safe**
//! when the robot's centre stays at least `radius_m` from every predicted human centre at
//! every step `1..=lookahead_steps`, each compared at the same instant. A safe control passes
//! unchanged. Otherwise the filter tries the backup controls — brake, and a set of escape
//! controls each held for `hold_steps` and then braking (for the double integrator the
//! strongest acceleration in 8 directions, for the unicycle forward, backward and turning
//! speeds) — and executes the safe one closest to the planner's control, or, when none is
//! safe, the one that keeps the largest clearance (moving away from a human who walks in).
//!
//! It is off in the paper protocol (the reference has no filter) and meant to be on when
//! deploying. Cost: at most 1 + 17 rollouts of `lookahead_steps` steps against `N` humans,
//! a few thousand flops, on the stack.

use crate::budget::{Budget, Unlimited};
use crate::planner::{Plan, Planner};
use crate::{ConfigError, Error, Human, Observation, Robot, RobotKind, RobotModel, RobotState, Vec2};

/// Settings of the [`SafetyFilter`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyConfig {
    /// Whether the filter runs (off in the reference configuration).
    pub enabled: bool,
    /// Distance the robot's centre must keep from every predicted human centre, m (the
    /// protocol's collision radius is 0.5 m).
    pub radius_m: f32,
    /// How far ahead the check looks, steps of [`crate::DT`] (10 = 1 s).
    pub lookahead_steps: usize,
    /// How long an escape control is held before braking, steps.
    pub hold_steps: usize,
}

impl Default for SafetyConfig {
    /// Off, with the settings it has when turned on: 0.55 m, 1 s ahead, escapes held 0.5 s.
    fn default() -> Self {
        Self { enabled: false, radius_m: 0.55, lookahead_steps: 10, hold_steps: 5 }
    }
}

impl SafetyConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// The first field out of range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.radius_m.is_finite() && self.radius_m >= 0.0) {
            return Err(ConfigError::SafetyRadius);
        }
        if self.lookahead_steps == 0 || self.lookahead_steps > MAX_LOOKAHEAD {
            return Err(ConfigError::SafetyLookahead);
        }
        if self.hold_steps == 0 || self.hold_steps > self.lookahead_steps {
            return Err(ConfigError::SafetyHold);
        }
        Ok(())
    }
}

/// Longest look-ahead the filter accepts, steps (5 s).
pub const MAX_LOOKAHEAD: usize = 50;

/// What the filter did with one control.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Filtered {
    /// The control to execute.
    pub control: Vec2,
    /// Whether it replaced the planner's control.
    pub intervened: bool,
    /// The executed control's clearance over the look-ahead, m (`inf` without humans).
    pub clearance_m: f32,
}

/// The filter for one robot model; see the module docs.
#[derive(Debug, Clone, Copy)]
pub struct SafetyFilter {
    robot: Robot,
    kind: RobotKind,
    cfg: SafetyConfig,
}

impl SafetyFilter {
    /// A filter for `kind`'s model.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when `cfg` does not validate.
    pub fn new(kind: RobotKind, cfg: SafetyConfig) -> Result<Self, Error> {
        Self::for_robot(kind.model(), cfg)
    }

    /// A filter for this robot model (its own limits, e.g. a double integrator's
    /// `max_speed`), which should be the one the planner plans for.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when `cfg` does not validate.
    pub fn for_robot(robot: Robot, cfg: SafetyConfig) -> Result<Self, Error> {
        cfg.validate()?;
        Ok(Self { robot, kind: robot.kind(), cfg })
    }

    /// The configuration.
    pub fn config(&self) -> &SafetyConfig {
        &self.cfg
    }

    /// The smallest distance, m, between the robot and any finite human when it executes
    /// `first` for `hold` steps from `s` and then brakes, over the look-ahead (`hold = 0`:
    /// brakes from the first step).
    fn clearance(&self, s: &RobotState, first: Vec2, hold: usize, humans: &[Human]) -> f32 {
        let mut x = *s;
        let mut worst = f32::INFINITY;
        for k in 1..=self.cfg.lookahead_steps {
            let u = if k <= hold { first } else { self.robot.brake(&x) };
            x = self.robot.step(&x, u);
            for h in humans {
                let d = crate::math::lanes::norm(x.pos - h.predict(k));
                // A NaN distance (non-finite human) is ignored, as the scene drops such humans.
                if d < worst {
                    worst = d;
                }
            }
        }
        worst
    }

    /// The escape controls of the model (besides braking).
    fn escapes(&self) -> ([Vec2; 16], usize) {
        let lim = self.robot.limits();
        let mut out = [Vec2::zeros(); 16];
        let mut n = 0;
        match self.kind {
            RobotKind::Unicycle => {
                for v in [lim.hi.x, 0.5 * lim.hi.x, 0.5 * lim.lo.x] {
                    for w in [lim.lo.y, 0.0, lim.hi.y] {
                        out[n] = Vec2::new(v, w);
                        n += 1;
                    }
                }
            }
            RobotKind::DoubleIntegrator | RobotKind::SingleIntegrator => {
                for i in 0..8 {
                    let a = i as f32 * core::f32::consts::FRAC_PI_4;
                    out[n] = lim.clamp(Vec2::new(libm::cosf(a) * lim.hi.x, libm::sinf(a) * lim.hi.y));
                    n += 1;
                }
            }
        }
        (out, n)
    }

    /// Filters the control `u` planned from `s` with the observed `humans` (world frame).
    /// Disabled, it passes `u` through. Enabled, a non-finite state or control gives the brake.
    pub fn filter(&self, s: &RobotState, humans: &[Human], u: Vec2) -> Filtered {
        if !self.cfg.enabled {
            return Filtered { control: u, intervened: false, clearance_m: f32::NAN };
        }
        let finite = s.pos.iter().chain(s.vel.iter()).all(|c| c.is_finite()) && s.heading.is_finite();
        if !finite || !u.iter().all(|c| c.is_finite()) {
            let brake = self.robot.brake(s);
            return Filtered { control: brake, intervened: true, clearance_m: f32::NAN };
        }
        let r = self.cfg.radius_m;
        let own = self.clearance(s, u, 1, humans);
        if own >= r {
            return Filtered { control: u, intervened: false, clearance_m: own };
        }
        // Backups: brake first, then the escapes; the safe one closest to `u`, else the
        // largest clearance (the planner's own control included, kept on a tie).
        let brake = self.robot.brake(s);
        let (esc, n) = self.escapes();
        let mut best_safe: Option<(f32, Vec2, f32)> = None; // (distance to u, control, clearance)
        let mut best_any = (own, u);
        let backups = core::iter::once((brake, 0)).chain(esc[..n].iter().map(|c| (*c, self.cfg.hold_steps)));
        for (c, hold) in backups {
            let cl = self.clearance(s, c, hold, humans);
            if cl >= r {
                let d = crate::math::lanes::norm(c - u);
                if best_safe.is_none_or(|(bd, _, _)| d < bd) {
                    best_safe = Some((d, c, cl));
                }
            }
            if cl > best_any.0 {
                best_any = (cl, c);
            }
        }
        match best_safe {
            Some((_, c, cl)) => Filtered { control: c, intervened: true, clearance_m: cl },
            None => Filtered { control: best_any.1, intervened: best_any.1 != u, clearance_m: best_any.0 },
        }
    }
}

/// The filter's own state after a planner, for a caller that keeps the planner elsewhere (the
/// C API keeps it beside the planner in the caller's storage). [`SafetyFiltered`] is a
/// planner and this stage; [`SafetyFilterStage::apply`] is the whole of the filter.
pub struct SafetyFilterStage<const H: usize> {
    filter: SafetyFilter,
    seq: [Vec2; H],
    interventions: u32,
    last_intervened: bool,
}

impl<const H: usize> SafetyFilterStage<H> {
    /// The stage of `filter`.
    pub fn new(filter: SafetyFilter) -> Self {
        Self { filter, seq: [Vec2::zeros(); H], interventions: 0, last_intervened: false }
    }

    /// The filter.
    pub fn filter(&self) -> &SafetyFilter {
        &self.filter
    }

    /// Steps since the last reset at which the filter replaced the planner's control.
    pub fn interventions(&self) -> u32 {
        self.interventions
    }

    /// Whether the last [`SafetyFilterStage::apply`] replaced the planner's control.
    pub fn last_step_intervened(&self) -> bool {
        self.last_intervened
    }

    /// The filter's answer to `obs`, given what the planner made of it (`planned`, its plan or
    /// its error): the filtered control, and a sequence that starts with it (the planner's
    /// after that, `1..=H` entries, the planner's cost). An error replaces nothing and passes
    /// on (the caller's fallback, braking, runs instead). Call it once per step.
    pub fn apply<'a>(&'a mut self, obs: &Observation<'_>, planned: Result<Plan<'a>, Error>) -> Result<Plan<'a>, Error> {
        self.last_intervened = false;
        let plan = planned?;
        let f = self.filter.filter(&obs.robot, obs.humans, plan.control);
        let n = plan.sequence.len().min(H);
        self.seq[..n].copy_from_slice(&plan.sequence[..n]);
        let cost = plan.cost;
        let len = n.max(1).min(H);
        if len > 0 {
            self.seq[0] = f.control;
        }
        self.last_intervened = f.intervened;
        self.interventions = self.interventions.saturating_add(u32::from(f.intervened));
        Ok(Plan { control: f.control, sequence: &self.seq[..len], cost })
    }

    /// Forgets the counts (a new episode).
    pub fn reset(&mut self) {
        self.interventions = 0;
        self.last_intervened = false;
    }
}

/// A planner with the [`SafetyFilter`] after it: `plan` returns the filtered control, and a
/// sequence that starts with it (the planner's sequence after that, in `H` entries at most).
pub struct SafetyFiltered<P, const H: usize> {
    inner: P,
    stage: SafetyFilterStage<H>,
}

impl<P: Planner, const H: usize> SafetyFiltered<P, H> {
    /// `inner` followed by `filter`.
    pub fn new(inner: P, filter: SafetyFilter) -> Self {
        Self { inner, stage: SafetyFilterStage::new(filter) }
    }

    /// The planner inside.
    pub fn inner(&self) -> &P {
        &self.inner
    }

    /// Steps since the last reset at which the filter replaced the planner's control.
    pub fn interventions(&self) -> u32 {
        self.stage.interventions()
    }
}

impl<P: Planner, const H: usize> Planner for SafetyFiltered<P, H> {
    /// The inner plan, filtered. An inner error is passed on (the caller brakes).
    fn plan(&mut self, obs: &Observation<'_>) -> Result<Plan<'_>, Error> {
        self.plan_within(obs, &mut Unlimited)
    }

    /// The inner planner's plan under `budget`, filtered (the filter itself is not cut).
    fn plan_within(&mut self, obs: &Observation<'_>, budget: &mut dyn Budget) -> Result<Plan<'_>, Error> {
        let planned = self.inner.plan_within(obs, budget);
        self.stage.apply(obs, planned)
    }

    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
        self.stage.reset();
    }

    crate::forward_to_inner!(inner; last_step_cut, last_step_restarted, last_step_kept_plan,
        last_step_braking_plan, last_step_goal_plan, last_step_held_goal);

    fn last_step_intervened(&self) -> bool {
        self.stage.last_step_intervened()
    }
}
