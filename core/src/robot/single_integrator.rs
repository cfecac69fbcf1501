//! Single integrator: `p += u·dt`, the model the CFM prior speaks.

use super::{ControlLimits, LaneStates, RobotModel, RobotState, check_track_args};
use crate::{DT, Error, Vec2, math::lanes::Lanes};

/// Single integrator: the control is the world-frame velocity (m/s), `p += u·dt`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SingleIntegrator {
    /// Limits on (v_x, v_y), m/s.
    pub limits: ControlLimits,
}

impl RobotModel for SingleIntegrator {
    #[inline]
    fn step(&self, s: &RobotState, u: Vec2) -> RobotState {
        let u = self.limits.clamp(u);
        RobotState { pos: s.pos + u * DT, heading: s.heading, vel: u }
    }

    #[inline]
    fn step_lanes(&self, s: &mut LaneStates, ux: &Lanes, uy: &Lanes) {
        let (ux, uy) = self.limits.clamp_lanes(ux, uy);
        for l in 0..ux.len() {
            s.x[l] += ux[l] * DT;
            s.y[l] += uy[l] * DT;
        }
        (s.vx, s.vy) = (ux, uy);
    }

    fn limits(&self) -> ControlLimits {
        self.limits
    }

    fn track(&self, start: &RobotState, velocities: &[Vec2], controls: &mut [Vec2]) -> Result<RobotState, Error> {
        check_track_args(start, velocities, controls)?;
        let mut s = *start;
        for (v, c) in velocities.iter().zip(controls.iter_mut()) {
            *c = self.limits.clamp(*v);
            s = self.step(&s, *c);
        }
        Ok(s)
    }
}
