//! The CFM-MPPI* configurations, measured once a trained model blob ships in `models/`.
//!
//! They build only with the `cfm` feature (`cargo build --release --features cfm`), because
//! the binaries embed `models/mlp-h128.fmb`, which is not committed yet. The blob is passed in,
//! so this file (like [`crate::config`]) can be included by the host test.
//!
//! Preview on the uncommitted int8 `mlp-h128` blob with the core of commit 0a384c0
//! (2026-12-13), measured like the MPPI configurations: both configurations gave host and
//! firmware controls bit-identical (host side: these builders with the same blob).
//! - cfm-mcu (10 steps): 163 669 840 median / 199 091 800 max instructions per step;
//!   157 064 B static RAM + 66 376 B stack (building; `plan()` alone 5 720 B); 226 448 B flash.
//! - cfm-paper (2 steps): 1 322 243 800 median / 1 503 126 360 max; 681 336 B static RAM +
//!   49 536 B stack; 223 296 B flash.

use super::config::{ROBOT, SEED};
use flowmppi_core::{
    Error,
    field::Field,
    mppi::MppiParams,
    planner::{CfmPlanner, CfmPlannerConfig, Refinement},
};

/// MPPI samples per refined mode of "cfm-mcu" (the paper uses 200).
pub const MCU_MODE_SAMPLES: usize = 16;

/// "cfm-mcu": CFM-MPPI*, 16 humans, S = 40 guided samples, horizon 80, K* = 4 modes, 8 Ki
/// floats of field scratch.
pub type CfmMcu = CfmPlanner<Field<'static>, 16, 40, { flowmppi_core::HORIZON }, 4, 8192>;

/// "cfm-paper": CFM-MPPI* as the host runs it: 32 humans, S = 200, K* = 10, 200 samples per
/// mode, 32 Ki floats of field scratch.
pub type CfmPaper = CfmPlanner<Field<'static>, 32, 200, { flowmppi_core::HORIZON }, 10, 32768>;

fn cfg(mode_samples: usize) -> CfmPlannerConfig {
    let mut cfg = CfmPlannerConfig::reference(ROBOT, Refinement::ModeSelective);
    cfg.mppi = MppiParams { samples: mode_samples, ..cfg.mppi };
    cfg
}

/// Builds "cfm-mcu" on the model `blob`.
///
/// # Errors
/// A blob that does not load, or scratch too small for it.
pub fn cfm_mcu(blob: &'static [u8]) -> Result<CfmMcu, Error> {
    CfmPlanner::new(Field::from_blob(blob)?, ROBOT.model(), cfg(MCU_MODE_SAMPLES), SEED)
}

/// Builds "cfm-paper" on the model `blob`.
///
/// # Errors
/// As [`cfm_mcu`].
pub fn cfm_paper(blob: &'static [u8]) -> Result<CfmPaper, Error> {
    CfmPlanner::new(Field::from_blob(blob)?, ROBOT.model(), cfg(200), SEED)
}
