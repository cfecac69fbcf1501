//! Environments the robot moves through: the social-force crowd and dataset replay.
//!
//! An [`Environment`] owns the humans' ground truth, advances it by one step of
//! [`flowmppi_core::DT`] after the robot moved, and produces what the planner observes
//! (possibly noisy). Everything is in the world frame, metres and m/s.

use flowmppi_core::{Human, RobotState, Vec2};

/// One episode's world, stepped in lock-step with the robot.
///
/// Contract: after `reset`-free construction, time is 0; [`Environment::step`] moves time
/// forward by `DT`; [`Environment::humans`] is the truth at the current time, so that the
/// runner compares robot and humans at the same instant.
pub trait Environment: Send {
    /// Where the robot starts (at rest).
    fn robot_start(&self) -> RobotState;
    /// The robot's goal, metres.
    fn goal(&self) -> Vec2;
    /// Number of steps in the episode (80 in the reference protocol).
    fn steps(&self) -> usize;
    /// The humans' true state now (positions and velocities).
    fn humans(&self) -> &[Human];
    /// What the planner observes now; `out` is cleared and refilled (no allocation once it
    /// has grown). Defaults to the truth.
    fn observe(&mut self, out: &mut Vec<Human>) {
        out.clear();
        out.extend_from_slice(self.humans());
    }
    /// Advances the humans by one step; `robot` is the robot's state at the end of the step
    /// (reactive crowds avoid it, replays ignore it).
    fn step(&mut self, robot: &RobotState);
}

pub mod sfm;

pub use sfm::{BarrierVelocity, SfmParams, SocialForceEnv};

pub mod replay;
