//! Double integrator `(p, v)` with acceleration controls, and velocity tracking.

use super::{ControlLimits, LaneStates, RobotModel, RobotState, check_track_args};
use crate::{DT, Error, Vec2, math::lanes::Lanes};

/// Double integrator: `p += v·dt` with the old `v`, then `v += a·dt`, and the new `v` scaled
/// down to `max_speed` where it is faster (a robot's speed limit; the reference has none,
/// `max_speed = ∞`, and then the step is exactly `v += a·dt`).
///
/// Tracking a velocity sequence `u`: `a_t = (u_{t+1} − u_t)/dt + k_p·(u_t − v)` (feed-forward
/// plus proportional feedback, `k_p` = 3 in the reference; the feed-forward is 0 at the last
/// step), clamped, in closed loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoubleIntegrator {
    /// Limits on (a_x, a_y), m/s².
    pub limits: ControlLimits,
    /// Proportional velocity-tracking gain, 1/s.
    pub kp: f32,
    /// Largest speed ‖v‖, m/s (world frame): a step that would end faster ends at this speed,
    /// in the same direction. `f32::INFINITY` (the reference) never limits, and neither does
    /// NaN; zero or a negative value holds the robot at rest (every step ends at speed 0), the
    /// safe reading of a limit that makes no sense. The host's configuration refuses all three.
    pub max_speed: f32,
}

impl Default for DoubleIntegrator {
    fn default() -> Self {
        Self { limits: ControlLimits::default(), kp: 3.0, max_speed: f32::INFINITY }
    }
}

impl DoubleIntegrator {
    /// `(vx, vy)` scaled down to `max_speed` when faster; otherwise times exactly 1.0, i.e.
    /// unchanged bit for bit (always with `max_speed = ∞`, and for a NaN speed). No branch, so
    /// that the lanes' loop stays one vector loop.
    #[inline(always)]
    fn limit_speed(&self, vx: f32, vy: f32) -> (f32, f32) {
        // A non-positive limit is 0: at rest (a negative one must not turn the robot round).
        let m = if self.max_speed > 0.0 { self.max_speed } else { 0.0 };
        let n2 = vx * vx + vy * vy;
        let scaled = m / crate::math::lanes::sqrt(n2);
        let k = if n2 > m * m { scaled } else { 1.0 };
        (vx * k, vy * k)
    }
}

impl RobotModel for DoubleIntegrator {
    #[inline]
    fn step(&self, s: &RobotState, a: Vec2) -> RobotState {
        let a = self.limits.clamp(a);
        let mut vel = s.vel + a * DT;
        // The reference (no limit) pays nothing for the limit; the bits are the same either way.
        if self.max_speed < f32::INFINITY {
            let (vx, vy) = self.limit_speed(vel.x, vel.y);
            vel = Vec2::new(vx, vy);
        }
        RobotState { pos: s.pos + s.vel * DT, heading: s.heading, vel }
    }

    #[inline]
    fn step_lanes(&self, s: &mut LaneStates, ax: &Lanes, ay: &Lanes) {
        let (ax, ay) = self.limits.clamp_lanes(ax, ay);
        // Two loops, so that the reference's (no limit) stays what it was, at no cost; with
        // `max_speed = ∞` (or NaN) `limit_speed` changes nothing, so both give `step`'s bits.
        if self.max_speed < f32::INFINITY {
            for l in 0..ax.len() {
                s.x[l] += s.vx[l] * DT;
                s.y[l] += s.vy[l] * DT;
                (s.vx[l], s.vy[l]) = self.limit_speed(s.vx[l] + ax[l] * DT, s.vy[l] + ay[l] * DT);
            }
        } else {
            for l in 0..ax.len() {
                s.x[l] += s.vx[l] * DT;
                s.y[l] += s.vy[l] * DT;
                s.vx[l] += ax[l] * DT;
                s.vy[l] += ay[l] * DT;
            }
        }
    }

    fn limits(&self) -> ControlLimits {
        self.limits
    }

    fn brake(&self, s: &RobotState) -> Vec2 {
        // `clamp` turns a NaN component into 0.
        self.limits.clamp(-s.vel / DT)
    }

    fn track(&self, start: &RobotState, velocities: &[Vec2], controls: &mut [Vec2]) -> Result<RobotState, Error> {
        check_track_args(start, velocities, controls)?;
        let mut s = *start;
        for t in 0..velocities.len() {
            let u = velocities[t];
            let ff = match velocities.get(t + 1) {
                Some(next) => (next - u) / DT,
                None => Vec2::zeros(),
            };
            let a = self.limits.clamp(ff + (u - s.vel) * self.kp);
            controls[t] = a;
            s = self.step(&s, a);
        }
        Ok(s)
    }
}
