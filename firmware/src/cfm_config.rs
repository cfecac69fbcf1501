//! The CFM-MPPI* configurations, on the int8 `mlp-h128` model that `models/` ships.
//!
//! The binaries embed `models/mlp-h128.fmb` and pass it in, so this file (like
//! [`super::config`]) has no `include_bytes!` and can be included by the host test.

use super::config::{ROBOT, SEED};
use core::mem::MaybeUninit;
use flowmppi_core::{
    Error,
    planner::{self, CfmPlannerConfig, Refinement},
    prior::Field,
};

/// Steps of the scenario "cfm-mcu" replays.
pub const MCU_STEPS: usize = 10;
/// Steps of the scenario "cfm-paper" replays (slow under QEMU).
pub const PAPER_STEPS: usize = 2;

/// "cfm-mcu": CFM-MPPI*, 16 humans, S = 40 guided samples, horizon 80, K* = 4 modes, 8 Ki
/// floats of field scratch on the M7 (`MCU_FIELD_SCRATCH`: 16 Ki in a host test built with
/// AVX-512, whose field evaluates 16 samples together), in the microcontroller configuration
/// (`CfmPlannerConfig::mcu`, `configs/mcu.toml`: the tuned weights, 4 cold and 3 warm flow
/// steps, 32 rollouts per mode). The core's `planner::CfmMcu`, so the two cannot drift.
pub type CfmMcu = planner::CfmMcu<'static>;

/// "cfm-paper": CFM-MPPI* as the host runs it by default (`CfmPlannerConfig::tuned`): 32
/// humans, S = 200, K* = 10, 200 samples per mode, 32 Ki floats of field scratch: the core's
/// `planner::CfmPaper`.
pub type CfmPaper = planner::CfmPaper<'static>;

/// Builds "cfm-mcu" on the model `blob`, in place in `slot` (no copy on the stack).
///
/// # Errors
/// A blob that does not load, or scratch too small for it.
pub fn cfm_mcu<'s>(slot: &'s mut MaybeUninit<CfmMcu>, blob: &'static [u8]) -> Result<&'s mut CfmMcu, Error> {
    let cfg = CfmPlannerConfig::mcu(ROBOT, Refinement::ModeSelective);
    planner::CfmPlanner::new_in(slot, Field::from_blob(blob)?, ROBOT.model(), cfg, SEED)
}

/// Builds "cfm-paper" on the model `blob`, in place in `slot`.
///
/// # Errors
/// As [`cfm_mcu`].
pub fn cfm_paper<'s>(slot: &'s mut MaybeUninit<CfmPaper>, blob: &'static [u8]) -> Result<&'s mut CfmPaper, Error> {
    let cfg = CfmPlannerConfig::tuned(ROBOT, Refinement::ModeSelective);
    planner::CfmPlanner::new_in(slot, Field::from_blob(blob)?, ROBOT.model(), cfg, SEED)
}
