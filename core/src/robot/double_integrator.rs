//! Double integrator `(p, v)` with acceleration controls, and velocity tracking.

use super::{ControlLimits, LaneStates, RobotModel, RobotState, check_track_args};
use crate::{DT, Error, Vec2, math::lanes::Lanes};

/// Double integrator: `p += v·dt` with the old `v`, then `v += a·dt`.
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
}

impl Default for DoubleIntegrator {
    fn default() -> Self {
        Self { limits: ControlLimits::default(), kp: 3.0 }
    }
}

impl RobotModel for DoubleIntegrator {
    #[inline]
    fn step(&self, s: &RobotState, a: Vec2) -> RobotState {
        let a = self.limits.clamp(a);
        RobotState { pos: s.pos + s.vel * DT, heading: s.heading, vel: s.vel + a * DT }
    }

    #[inline]
    fn step_lanes(&self, s: &mut LaneStates, ax: &Lanes, ay: &Lanes) {
        let (ax, ay) = self.limits.clamp_lanes(ax, ay);
        for l in 0..ax.len() {
            s.x[l] += s.vx[l] * DT;
            s.y[l] += s.vy[l] * DT;
            s.vx[l] += ax[l] * DT;
            s.vy[l] += ay[l] * DT;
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
