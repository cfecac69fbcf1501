//! `flowmppi firmware-scenario`: records a few closed-loop steps of the simulated crowd as the
//! small binary file that the firmware (`firmware/`) embeds and replays.
//!
//! The recording drives the robot in closed loop with a host planner (the paper's "mppi" by
//! default) through the social-force crowd of one scenario, exactly as `flowmppi eval`
//! steps it, and stores what the planner observed at each step: robot state, goal, humans.
//! The firmware and the host test then plan on these fixed observations (open-loop replay),
//! so both see bit-identical inputs.
//!
//! File format "FMSC" version 1 (little-endian): see `firmware/src/scenario.rs`, the decoder
//! that both the firmware and `tests/tests/firmware_replay.rs` use.

use crate::env::{SfmParams, SocialForceEnv};
use crate::eval::runner::{EpisodeConfig, Record, run_episode};
use crate::planners;
use anyhow::{Context, Result, ensure};
use flowmppi_core::{Human, Planner, RobotKind, RobotState, Vec2};
use std::path::PathBuf;

/// The format's magic and version (must match `firmware/src/scenario.rs`).
pub const MAGIC: [u8; 4] = *b"FMSC";
/// See [`MAGIC`].
pub const VERSION: u32 = 1;

/// One recorded observation.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedStep {
    /// The robot's state, world frame.
    pub robot: RobotState,
    /// The goal, m.
    pub goal: Vec2,
    /// The observed humans.
    pub humans: Vec<Human>,
}

/// Runs `steps` closed-loop steps of social-force scenario `scenario`, the unicycle driven by
/// `planner` (already reset), and returns the observations the planner saw.
///
/// # Errors
/// A crowd that cannot be drawn.
pub fn record(scenario: u64, steps: usize, planner: &mut dyn Planner) -> Result<Vec<RecordedStep>> {
    let robot = RobotKind::Unicycle.model();
    let mut env = SocialForceEnv::new(SfmParams::default(), scenario)?;
    let cfg = EpisodeConfig {
        record: Record { trajectory: true, plan_steps: Vec::new() },
        max_steps: Some(steps),
        ..EpisodeConfig::default()
    };
    let ep = run_episode(scenario as usize, &mut env, robot, planner, &cfg, None);
    let t = ep.trajectory.context("the episode driver recorded no trajectory")?;
    Ok(t.robot.iter().zip(t.observed).map(|(s, humans)| RecordedStep { robot: *s, goal: t.goal, humans }).collect())
}

/// Encodes recorded steps in the "FMSC" v1 format.
pub fn encode(scenario: u32, steps: &[RecordedStep]) -> Vec<u8> {
    let mut b = Vec::new();
    let f = |b: &mut Vec<u8>, x: f32| b.extend_from_slice(&x.to_bits().to_le_bytes());
    b.extend_from_slice(&MAGIC);
    b.extend_from_slice(&VERSION.to_le_bytes());
    b.extend_from_slice(&(steps.len() as u32).to_le_bytes());
    b.extend_from_slice(&scenario.to_le_bytes());
    for s in steps {
        for x in [s.robot.pos.x, s.robot.pos.y, s.robot.heading, s.robot.vel.x, s.robot.vel.y, s.goal.x, s.goal.y] {
            f(&mut b, x);
        }
        b.extend_from_slice(&(s.humans.len() as u32).to_le_bytes());
        for h in &s.humans {
            for x in [h.pos.x, h.pos.y, h.vel.x, h.vel.y] {
                f(&mut b, x);
            }
        }
    }
    b
}

/// Arguments of `flowmppi firmware-scenario`.
#[derive(clap::Args, Debug)]
pub struct FirmwareScenarioArgs {
    /// Output file (the firmware embeds `firmware/scenario.bin`).
    #[arg(long)]
    pub out: PathBuf,
    /// Social-force scenario index (seeds the crowd and the recording planner).
    #[arg(long, default_value_t = 0)]
    pub scenario: u32,
    /// Steps to record.
    #[arg(long, default_value_t = 10)]
    pub steps: usize,
    /// Host planner that drives the robot while recording.
    #[arg(long, default_value = "mppi")]
    pub planner: String,
}

/// Runs `flowmppi firmware-scenario`.
///
/// # Errors
/// An unknown planner, those of [`record`], zero steps, or an unwritable output file.
pub fn run(a: FirmwareScenarioArgs) -> Result<()> {
    ensure!(a.steps > 0, "--steps must be at least 1");
    crate::output::check_writable(&a.out)?;
    // The reference configuration, so that the recorded crowd (and the firmware goldens made
    // from it) does not move when the host's default configuration does.
    let reference = crate::planner_config::PlannerConfig::reference();
    let mut planner =
        planners::build_with(&a.planner, RobotKind::Unicycle.model(), u64::from(a.scenario), None, &reference)?;
    let steps = record(u64::from(a.scenario), a.steps, planner.as_mut())?;
    let bytes = encode(a.scenario, &steps);
    crate::output::write_atomic(&a.out, &bytes)?;
    println!(
        "wrote {} steps ({} bytes) of sfm scenario {} to {}",
        steps.len(),
        bytes.len(),
        a.scenario,
        a.out.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use flowmppi_core::planner::{MppiPlanner, MppiPlannerConfig};

    #[test]
    fn encodes_header_and_sizes() {
        let robot = RobotKind::Unicycle.model();
        let mut p = MppiPlanner::<32, 80>::new(robot, MppiPlannerConfig::reference(robot.kind()), 3);
        let steps = record(3, 2, &mut p).unwrap();
        assert_eq!(steps.len(), 2);
        let b = encode(3, &steps);
        assert_eq!(&b[..4], b"FMSC");
        let n: usize = steps.iter().map(|s| s.humans.len()).sum();
        assert_eq!(b.len(), 16 + 2 * 32 + 16 * n);
        assert_eq!(u32::from_le_bytes(b[8..12].try_into().unwrap()), 2);
    }
}
