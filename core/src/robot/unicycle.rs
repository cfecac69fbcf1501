//! Unicycle `(x, y, θ)` with controls `(v, ω)`, and control-point tracking.
//!
//! Its sines and cosines are [`lanes::sincos`] (single-precision arithmetic only).

use super::{ControlLimits, LaneStates, RobotModel, RobotState, check_track_args, track_each, wrap_angle};
use crate::{
    DT, Error, Vec2,
    math::lanes::{self, LANES, Lanes},
};

/// Unicycle: `x += v cosθ dt`, `y += v sinθ dt`, `θ += ω dt` (wrapped), explicit Euler.
///
/// Tracking a world-frame velocity `(v_x, v_y)` uses the control point at distance
/// `offset` ahead of the axle (feedback linearisation):
/// `v = v_x cosθ + v_y sinθ`, `ω = (−v_x sinθ + v_y cosθ)/offset`, converted step by step
/// in closed loop, then clamped. In continuous time the control point then moves at exactly
/// `(v_x, v_y)` while the limits are not active; the Euler step adds an error of order
/// `offset·ω²·dt²/2` per step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unicycle {
    /// Limits on (v in m/s, ω in rad/s).
    pub limits: ControlLimits,
    /// Control-point offset d ahead of the axle, metres (reference: 0.1).
    pub offset: f32,
}

impl Default for Unicycle {
    fn default() -> Self {
        Self { limits: ControlLimits::default(), offset: 0.1 }
    }
}

impl Unicycle {
    /// The unclamped `(v, ω)` that moves the control point at world velocity `vel` from
    /// heading `heading`. A non-positive or non-finite offset falls back to 0.1 m.
    #[inline]
    pub fn velocity_to_control(&self, heading: f32, vel: Vec2) -> Vec2 {
        self.control_for(lanes::sincos(heading), vel)
    }

    /// [`Unicycle::velocity_to_control`] given `(sin θ, cos θ)`.
    #[inline]
    fn control_for(&self, (s, c): (f32, f32), vel: Vec2) -> Vec2 {
        let d = if self.offset.is_finite() && self.offset > 0.0 { self.offset } else { 0.1 };
        Vec2::new(vel.x * c + vel.y * s, (-vel.x * s + vel.y * c) / d)
    }

    /// [`RobotModel::step`] given `(sin θ, cos θ)` of the state's heading.
    #[inline]
    fn step_from(&self, st: &RobotState, u: Vec2, (s, c): (f32, f32)) -> RobotState {
        let u = self.limits.clamp(u);
        let vel = Vec2::new(u.x * c, u.x * s);
        RobotState { pos: st.pos + vel * DT, heading: wrap_angle(st.heading + u.y * DT), vel }
    }
}

impl RobotModel for Unicycle {
    #[inline]
    fn step(&self, st: &RobotState, u: Vec2) -> RobotState {
        self.step_from(st, u, lanes::sincos(st.heading))
    }

    #[inline]
    fn step_lanes(&self, s: &mut LaneStates, ux: &Lanes, uy: &Lanes) {
        use core::f32::consts::PI;
        let (ux, uy) = self.limits.clamp_lanes(ux, uy);
        let (sin, cos) = lanes::sincosf(&s.heading);
        let mut wrapped = true;
        for l in 0..ux.len() {
            let (vx, vy) = (ux[l] * cos[l], ux[l] * sin[l]);
            s.x[l] += vx * DT;
            s.y[l] += vy * DT;
            (s.vx[l], s.vy[l]) = (vx, vy);
            let a = s.heading[l] + uy[l] * DT;
            // wrap_angle's own fast path; the rare other lanes are wrapped below.
            wrapped &= a > -PI && a <= PI;
            s.heading[l] = a;
        }
        if !wrapped {
            s.heading.iter_mut().for_each(|a| *a = wrap_angle(*a));
        }
    }

    fn limits(&self) -> ControlLimits {
        self.limits
    }

    fn tracked_point(&self, s: &RobotState) -> Vec2 {
        let (sin, cos) = lanes::sincos(s.heading);
        s.pos + Vec2::new(cos, sin) * self.offset
    }

    fn track(&self, start: &RobotState, velocities: &[Vec2], controls: &mut [Vec2]) -> Result<RobotState, Error> {
        check_track_args(start, velocities, controls)?;
        let mut s = *start;
        for (v, c) in velocities.iter().zip(controls.iter_mut()) {
            // One sine and cosine of the heading serve the conversion and the step.
            let sc = lanes::sincos(s.heading);
            *c = self.limits.clamp(self.control_for(sc, *v));
            s = self.step_from(&s, *c, sc);
        }
        Ok(s)
    }

    /// The lanes' headings side by side: the controls depend on the heading alone, so only
    /// it is carried (the operations of [`Unicycle::track`]'s `step_from`, lane by lane).
    /// Sequences of different lengths go lane by lane through `track`.
    fn track_lanes(
        &self,
        start: &RobotState,
        velocities: &[&[Vec2]; LANES],
        controls: &mut [&mut [Vec2]; LANES],
    ) -> Result<(), Error> {
        use core::f32::consts::PI;
        let h = velocities[0].len();
        if LANES == 1 || velocities.iter().any(|v| v.len() != h) {
            return track_each(self, start, velocities, controls);
        }
        for (v, c) in velocities.iter().zip(controls.iter()) {
            check_track_args(start, v, c)?;
        }
        let mut heading = [start.heading; LANES];
        for t in 0..h {
            let (sin, cos) = lanes::sincosf(&heading);
            let mut wrapped = true;
            for l in 0..LANES {
                let c = self.limits.clamp(self.control_for((sin[l], cos[l]), velocities[l][t]));
                controls[l][t] = c;
                // `step_from`'s heading: the control clamped again (a no-op on a clamped one,
                // kept for the same bits), then wrapped.
                let a = heading[l] + self.limits.clamp(c).y * DT;
                // wrap_angle's own fast path; the rare other lanes are wrapped below.
                wrapped &= a > -PI && a <= PI;
                heading[l] = a;
            }
            if !wrapped {
                heading.iter_mut().for_each(|a| *a = wrap_angle(*a));
            }
        }
        Ok(())
    }
}
