//! `StraightToGoal`: a trivial planner that heads straight for the goal and ignores the
//! humans. A sanity baseline for the runner and its tests (it collides whenever someone is
//! in the way), not a method of the paper.

use flowmppi_core::{DT, Error, Observation, Plan, Planner, Robot, RobotModel, Vec2};

/// Deceleration of the planned speed profile near the goal, m/s².
pub const BRAKE: f32 = 1.0;

/// Drives straight to the goal at `speed` (m/s), braking at [`BRAKE`] so as to stop on it; the velocity
/// sequence is converted into the robot's controls by [`RobotModel::track`].
#[derive(Debug, Clone)]
pub struct StraightToGoal {
    robot: Robot,
    speed: f32,
    velocities: Vec<Vec2>,
    controls: Vec<Vec2>,
}

impl StraightToGoal {
    /// A planner for `robot` at `speed` m/s (non-finite or negative: 1 m/s) with a plan of
    /// `horizon` steps (at least 1).
    pub fn new(robot: Robot, speed: f32, horizon: usize) -> Self {
        let speed = if speed.is_finite() && speed >= 0.0 { speed } else { 1.0 };
        let h = horizon.max(1);
        Self { robot, speed, velocities: vec![Vec2::zeros(); h], controls: vec![Vec2::zeros(); h] }
    }
}

impl Planner for StraightToGoal {
    fn plan(&mut self, obs: &Observation<'_>) -> Result<Plan<'_>, Error> {
        if !obs.robot.is_finite() {
            return Err(Error::InvalidRobotState);
        }
        if !(obs.goal.x.is_finite() && obs.goal.y.is_finite()) {
            return Err(Error::InvalidGoal);
        }
        let to_goal = obs.goal - self.robot.tracked_point(&obs.robot);
        let dist = to_goal.norm();
        let dir = if dist > 1e-6 { to_goal / dist } else { Vec2::zeros() };
        let mut left = dist;
        for v in self.velocities.iter_mut() {
            let s = self.speed.min(left / DT).min((2.0 * BRAKE * left).sqrt());
            *v = dir * s;
            left = (left - s * DT).max(0.0);
        }
        self.robot.track(&obs.robot, &self.velocities, &mut self.controls)?;
        Ok(Plan { control: self.controls[0], sequence: &self.controls, cost: dist })
    }

    fn reset(&mut self, _seed: u64) {}

    fn name(&self) -> &'static str {
        "straight"
    }
}
