//! Robot models behind one trait, and the conversion of a single-integrator velocity
//! sequence (what the CFM prior proposes) into each robot's own controls.
//!
//! Every model uses [`DT`](crate::DT) = 0.1 s and clamps its controls to [`ControlLimits`]
//! (±2 by default). A non-finite control is replaced by zero (stop) before clamping, so a
//! NaN can never enter the state.

mod double_integrator;
mod single_integrator;
mod unicycle;

pub use double_integrator::DoubleIntegrator;
pub use single_integrator::SingleIntegrator;
pub use unicycle::Unicycle;

use crate::{
    Error, Vec2,
    math::lanes::{LANES, Lanes},
};

/// The state shared by all robot models, world frame.
///
/// Each model reads and writes the fields it has: the single integrator and the double
/// integrator ignore `heading`; the unicycle keeps `vel` as its last world-frame velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotState {
    /// Position of the robot centre, metres.
    pub pos: Vec2,
    /// Heading, radians, wrapped to (−π, π].
    pub heading: f32,
    /// Velocity, m/s.
    pub vel: Vec2,
}

impl RobotState {
    /// At rest at the origin, heading +x: the start of every reference episode.
    pub const AT_REST_ORIGIN: Self = Self { pos: Vec2::new(0.0, 0.0), heading: 0.0, vel: Vec2::new(0.0, 0.0) };

    /// At rest at `pos` with heading `heading` (rad).
    pub const fn at_rest(pos: Vec2, heading: f32) -> Self {
        Self { pos, heading, vel: Vec2::new(0.0, 0.0) }
    }

    /// `true` when no field is NaN or infinite.
    pub fn is_finite(&self) -> bool {
        self.pos.x.is_finite()
            && self.pos.y.is_finite()
            && self.heading.is_finite()
            && self.vel.x.is_finite()
            && self.vel.y.is_finite()
    }
}

/// [`LANES`] robot states side by side (structure of arrays), for batched rollouts.
/// Units and frame as [`RobotState`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneStates {
    /// Positions x, metres.
    pub x: Lanes,
    /// Positions y, metres.
    pub y: Lanes,
    /// Headings, rad.
    pub heading: Lanes,
    /// Velocities x, m/s.
    pub vx: Lanes,
    /// Velocities y, m/s.
    pub vy: Lanes,
}

impl LaneStates {
    /// Every lane at `s`.
    pub fn splat(s: &RobotState) -> Self {
        Self {
            x: [s.pos.x; LANES],
            y: [s.pos.y; LANES],
            heading: [s.heading; LANES],
            vx: [s.vel.x; LANES],
            vy: [s.vel.y; LANES],
        }
    }

    /// Lane `l` (`l < LANES`; a larger index reads the last lane).
    #[inline]
    pub fn get(&self, l: usize) -> RobotState {
        let l = l.min(LANES - 1);
        RobotState {
            pos: Vec2::new(self.x[l], self.y[l]),
            heading: self.heading[l],
            vel: Vec2::new(self.vx[l], self.vy[l]),
        }
    }

    /// Sets lane `l` (`l < LANES`; a larger index is ignored).
    #[inline]
    pub fn set(&mut self, l: usize, s: &RobotState) {
        if l < LANES {
            (self.x[l], self.y[l], self.heading[l]) = (s.pos.x, s.pos.y, s.heading);
            (self.vx[l], self.vy[l]) = (s.vel.x, s.vel.y);
        }
    }
}

impl ControlLimits {
    /// [`ControlLimits::clamp`] on every lane.
    #[inline(always)]
    pub fn clamp_lanes(&self, ux: &Lanes, uy: &Lanes) -> (Lanes, Lanes) {
        (
            core::array::from_fn(|l| clamp_component(ux[l], self.lo.x, self.hi.x)),
            core::array::from_fn(|l| clamp_component(uy[l], self.lo.y, self.hi.y)),
        )
    }
}

/// Box limits on a model's two controls: `lo ≤ u ≤ hi` per component.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlLimits {
    /// Lower bound per component.
    pub lo: Vec2,
    /// Upper bound per component.
    pub hi: Vec2,
}

impl ControlLimits {
    /// `−a ≤ u ≤ a` on both components.
    pub const fn symmetric(a: f32) -> Self {
        Self { lo: Vec2::new(-a, -a), hi: Vec2::new(a, a) }
    }

    /// Clamps `u` into the box; a non-finite component becomes 0 first (then clamped).
    #[inline]
    pub fn clamp(&self, u: Vec2) -> Vec2 {
        Vec2::new(clamp_component(u.x, self.lo.x, self.hi.x), clamp_component(u.y, self.lo.y, self.hi.y))
    }

    /// `true` when `u` lies in the box (NaN does not).
    pub fn contains(&self, u: Vec2) -> bool {
        u.x >= self.lo.x && u.x <= self.hi.x && u.y >= self.lo.y && u.y <= self.hi.y
    }

    /// `true` when `lo ≤ hi` and all bounds are finite.
    pub fn is_valid(&self) -> bool {
        self.lo.x.is_finite()
            && self.lo.y.is_finite()
            && self.hi.x.is_finite()
            && self.hi.y.is_finite()
            && self.lo.x <= self.hi.x
            && self.lo.y <= self.hi.y
    }
}

/// One component of [`ControlLimits::clamp`]: a non-finite value becomes 0, then `[lo, hi]`.
#[inline(always)]
fn clamp_component(x: f32, lo: f32, hi: f32) -> f32 {
    let x = if x.is_finite() { x } else { 0.0 };
    x.max(lo).min(hi)
}

impl Default for ControlLimits {
    /// ±2, the reference's limits for every model.
    fn default() -> Self {
        Self::symmetric(2.0)
    }
}

/// A robot's discrete-time dynamics (dt = [`DT`](crate::DT)) and the tracking of a
/// single-integrator velocity sequence.
///
/// Contract:
/// - [`step`](RobotModel::step) clamps the control to [`limits`](RobotModel::limits) (a
///   non-finite control counts as zero) and so keeps a finite state finite.
/// - [`track`](RobotModel::track) converts, in closed loop from `start`, a sequence of desired
///   world-frame velocities (m/s) into this model's controls, one per velocity, each already
///   clamped. It writes `velocities.len()` controls and returns the final state.
pub trait RobotModel {
    /// Advances the state by one step of `u` (clamped).
    fn step(&self, s: &RobotState, u: Vec2) -> RobotState;

    /// The box limits of the controls.
    fn limits(&self) -> ControlLimits;

    /// The control that brings the robot closest to rest in one step, within the limits: the
    /// safe fallback when a planner fails. Zero for the velocity-controlled models (they
    /// stop at once); for the double integrator the deceleration `−v/dt`, clamped. A
    /// non-finite state gives zero.
    fn brake(&self, s: &RobotState) -> Vec2 {
        let _ = s;
        Vec2::zeros()
    }

    /// The point that tracks the single-integrator velocities: the robot centre, or for the
    /// unicycle its control point ahead of the axle.
    fn tracked_point(&self, s: &RobotState) -> Vec2 {
        s.pos
    }

    /// Converts desired velocities into controls, in closed loop.
    ///
    /// # Errors
    /// [`Error::BufferTooSmall`] when `controls` is shorter than `velocities`;
    /// [`Error::InvalidRobotState`] when `start` is not finite.
    fn track(&self, start: &RobotState, velocities: &[Vec2], controls: &mut [Vec2]) -> Result<RobotState, Error>;

    /// [`RobotModel::track`] of [`LANES`] velocity sequences from the same `start`: lane `l`'s
    /// controls into `controls[l]`.
    ///
    /// Contract: every lane gets bit for bit the controls of `track`, and the first error
    /// of `track` in lane order is returned. The default calls `track` lane by lane; the
    /// unicycle overrides it with lane-wise code (its tracking is one long chain of dependent
    /// operations per sequence, which lanes run side by side).
    ///
    /// # Errors
    /// As [`RobotModel::track`].
    fn track_lanes(
        &self,
        start: &RobotState,
        velocities: &[&[Vec2]; LANES],
        controls: &mut [&mut [Vec2]; LANES],
    ) -> Result<(), Error> {
        track_each(self, start, velocities, controls)
    }

    /// Advances [`LANES`] robots by one step each, lane `l` with control `(ux[l], uy[l])`.
    ///
    /// Contract: every lane ends bit for bit where [`RobotModel::step`] would take it. The
    /// default calls `step` lane by lane; the built-in models override it with lane-wise code
    /// that vectorises.
    fn step_lanes(&self, s: &mut LaneStates, ux: &Lanes, uy: &Lanes) {
        for l in 0..LANES {
            let n = self.step(&s.get(l), Vec2::new(ux[l], uy[l]));
            s.set(l, &n);
        }
    }

    /// Rolls out `controls` from `start`, writing the state after each control into `states`.
    ///
    /// # Errors
    /// [`Error::BufferTooSmall`] when `states` is shorter than `controls`.
    fn rollout(&self, start: &RobotState, controls: &[Vec2], states: &mut [RobotState]) -> Result<(), Error> {
        if states.len() < controls.len() {
            return Err(Error::BufferTooSmall);
        }
        let mut s = *start;
        for (u, out) in controls.iter().zip(states.iter_mut()) {
            s = self.step(&s, *u);
            *out = s;
        }
        Ok(())
    }
}

/// Which robot model: a plain tag for configuration and command lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RobotKind {
    /// `p += u·dt`.
    SingleIntegrator,
    /// `(x, y, θ)` with controls `(v, ω)`.
    Unicycle,
    /// `(p, v)` with controls `a`.
    DoubleIntegrator,
}

impl RobotKind {
    /// The model with the reference parameters.
    pub fn model(self) -> Robot {
        match self {
            RobotKind::SingleIntegrator => Robot::SingleIntegrator(SingleIntegrator::default()),
            RobotKind::Unicycle => Robot::Unicycle(Unicycle::default()),
            RobotKind::DoubleIntegrator => Robot::DoubleIntegrator(DoubleIntegrator::default()),
        }
    }

    /// The name used on command lines and in CSV files.
    pub const fn name(self) -> &'static str {
        match self {
            RobotKind::SingleIntegrator => "single-integrator",
            RobotKind::Unicycle => "unicycle",
            RobotKind::DoubleIntegrator => "double-integrator",
        }
    }
}

/// Any of the robot models, chosen at run time. Dispatches by `match`, no `dyn`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Robot {
    /// See [`SingleIntegrator`].
    SingleIntegrator(SingleIntegrator),
    /// See [`Unicycle`].
    Unicycle(Unicycle),
    /// See [`DoubleIntegrator`].
    DoubleIntegrator(DoubleIntegrator),
}

impl Robot {
    /// The tag of this model.
    pub fn kind(&self) -> RobotKind {
        match self {
            Robot::SingleIntegrator(_) => RobotKind::SingleIntegrator,
            Robot::Unicycle(_) => RobotKind::Unicycle,
            Robot::DoubleIntegrator(_) => RobotKind::DoubleIntegrator,
        }
    }

    /// This model with the double integrator's top speed set to `max_speed` (m/s;
    /// [`DoubleIntegrator::max_speed`], +inf for none); the other models have no such
    /// setting and are returned as they are.
    pub fn with_max_speed(self, max_speed: f32) -> Self {
        match self {
            Robot::DoubleIntegrator(m) => Robot::DoubleIntegrator(DoubleIntegrator { max_speed, ..m }),
            other => other,
        }
    }
}

impl RobotModel for Robot {
    #[inline]
    fn step(&self, s: &RobotState, u: Vec2) -> RobotState {
        match self {
            Robot::SingleIntegrator(m) => m.step(s, u),
            Robot::Unicycle(m) => m.step(s, u),
            Robot::DoubleIntegrator(m) => m.step(s, u),
        }
    }
    fn limits(&self) -> ControlLimits {
        match self {
            Robot::SingleIntegrator(m) => m.limits(),
            Robot::Unicycle(m) => m.limits(),
            Robot::DoubleIntegrator(m) => m.limits(),
        }
    }
    fn brake(&self, s: &RobotState) -> Vec2 {
        match self {
            Robot::SingleIntegrator(m) => m.brake(s),
            Robot::Unicycle(m) => m.brake(s),
            Robot::DoubleIntegrator(m) => m.brake(s),
        }
    }
    fn tracked_point(&self, s: &RobotState) -> Vec2 {
        match self {
            Robot::SingleIntegrator(m) => m.tracked_point(s),
            Robot::Unicycle(m) => m.tracked_point(s),
            Robot::DoubleIntegrator(m) => m.tracked_point(s),
        }
    }
    #[inline]
    fn step_lanes(&self, s: &mut LaneStates, ux: &Lanes, uy: &Lanes) {
        match self {
            Robot::SingleIntegrator(m) => m.step_lanes(s, ux, uy),
            Robot::Unicycle(m) => m.step_lanes(s, ux, uy),
            Robot::DoubleIntegrator(m) => m.step_lanes(s, ux, uy),
        }
    }
    fn track(&self, start: &RobotState, v: &[Vec2], c: &mut [Vec2]) -> Result<RobotState, Error> {
        match self {
            Robot::SingleIntegrator(m) => m.track(start, v, c),
            Robot::Unicycle(m) => m.track(start, v, c),
            Robot::DoubleIntegrator(m) => m.track(start, v, c),
        }
    }
    fn track_lanes(&self, start: &RobotState, v: &[&[Vec2]; LANES], c: &mut [&mut [Vec2]; LANES]) -> Result<(), Error> {
        match self {
            Robot::SingleIntegrator(m) => m.track_lanes(start, v, c),
            Robot::Unicycle(m) => m.track_lanes(start, v, c),
            Robot::DoubleIntegrator(m) => m.track_lanes(start, v, c),
        }
    }
}

/// [`RobotModel::track_lanes`] lane by lane through `track` (its default).
pub(crate) fn track_each<M: RobotModel + ?Sized>(
    m: &M,
    start: &RobotState,
    velocities: &[&[Vec2]; LANES],
    controls: &mut [&mut [Vec2]; LANES],
) -> Result<(), Error> {
    for (v, c) in velocities.iter().zip(controls.iter_mut()) {
        m.track(start, v, c)?;
    }
    Ok(())
}

/// Checks the arguments shared by every `track` implementation.
pub(crate) fn check_track_args(start: &RobotState, velocities: &[Vec2], controls: &[Vec2]) -> Result<(), Error> {
    if controls.len() < velocities.len() {
        return Err(Error::BufferTooSmall);
    }
    if !start.is_finite() {
        return Err(Error::InvalidRobotState);
    }
    Ok(())
}

/// Wraps an angle to (−π, π]. Non-finite input gives 0.
#[inline]
pub fn wrap_angle(a: f32) -> f32 {
    use core::f32::consts::{PI, TAU};
    if !a.is_finite() {
        return 0.0;
    }
    // Fast paths: one control step turns by at most a few tenths of a radian.
    if a > -PI && a <= PI {
        return a;
    }
    if a > PI && a <= PI + TAU {
        let w = a - TAU;
        return if w <= -PI { w + TAU } else { w };
    }
    if a <= -PI && a > -PI - TAU {
        let w = a + TAU;
        return if w > PI { w - TAU } else { w };
    }
    let mut w = libm::fmodf(a + PI, TAU);
    if w < 0.0 {
        w += TAU;
    }
    let w = w - PI;
    if w <= -PI { w + TAU } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_range() {
        for i in -100..100 {
            let a = i as f32 * 0.37;
            let w = wrap_angle(a);
            assert!(w > -core::f32::consts::PI - 1e-6 && w <= core::f32::consts::PI + 1e-6);
            assert!(libm::fabsf(libm::sinf(w) - libm::sinf(a)) < 1e-4);
        }
        assert_eq!(wrap_angle(f32::NAN), 0.0);
    }

    #[test]
    fn clamp_handles_nan_and_limits() {
        let l = ControlLimits::default();
        assert_eq!(l.clamp(Vec2::new(f32::NAN, 5.0)), Vec2::new(0.0, 2.0));
        assert_eq!(l.clamp(Vec2::new(f32::NEG_INFINITY, -5.0)), Vec2::new(0.0, -2.0));
    }
}
