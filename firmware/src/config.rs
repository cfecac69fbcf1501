//! The planner configurations the firmware ships, shared with the host test.
//!
//! `tests/tests/firmware_replay.rs` includes this file by path, so the host builds exactly
//! the same planner (same const generics, parameters and seed) as the firmware binary of the
//! same name. Only `flowmppi-core` is used here.

use flowmppi_core::{
    Plan, RobotKind, Vec2,
    planner::{MppiPlanner, MppiPlannerConfig},
    rng::NormalMethod,
};

/// The planner seed of every configuration.
pub const SEED: u64 = 7;

/// "mppi-mcu": MPPI for a Cortex-M7 budget: 16 nearest humans, horizon 80, 160 samples, the
/// tuned costs (`MppiPlannerConfig::mcu`, `configs/mcu.toml`).
pub type MppiMcu = MppiPlanner<16, { flowmppi_core::HORIZON }>;

/// "mppi-paper": the paper's MPPI baseline as the host runs it by default (32 humans,
/// horizon 80, 2000 samples, `MppiPlannerConfig::tuned`).
pub type MppiPaper = MppiPlanner<32, { flowmppi_core::HORIZON }>;

/// Steps of the scenario each configuration replays (the paper one is slow under QEMU).
pub const MCU_STEPS: usize = 10;
/// See [`MCU_STEPS`].
pub const PAPER_STEPS: usize = 3;

/// The robot of every configuration.
pub const ROBOT: RobotKind = RobotKind::Unicycle;

/// Builds "mppi-mcu".
pub fn mppi_mcu() -> MppiMcu {
    MppiPlanner::new(ROBOT.model(), MppiPlannerConfig::mcu(ROBOT), SEED)
}

/// Builds "mppi-mcu-ziggurat": "mppi-mcu" with the ziggurat normal generator
/// (`normals = "ziggurat"`) instead of the polar method, so that the firmware replay checks
/// the ziggurat's draws on the Cortex-M7 against the host's, bit for bit.
pub fn mppi_mcu_ziggurat() -> MppiMcu {
    let cfg = MppiPlannerConfig { normals: NormalMethod::Ziggurat, ..MppiPlannerConfig::mcu(ROBOT) };
    MppiPlanner::new(ROBOT.model(), cfg, SEED)
}

/// Builds "mppi-paper".
pub fn mppi_paper() -> MppiPaper {
    MppiPlanner::new(ROBOT.model(), MppiPlannerConfig::tuned(ROBOT), SEED)
}

/// 64-bit FNV-1a over the bits of a control sequence (x then y of each control), so that one
/// line compares the whole planned sequence.
pub fn sequence_hash(seq: &[Vec2]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for u in seq {
        for b in u.x.to_bits().to_le_bytes().into_iter().chain(u.y.to_bits().to_le_bytes()) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// Writes the comparable part of one step's line: the chosen control as hex `f32` bits, the
/// plan cost's bits, the hash of the planned sequence and its length, then the control in
/// decimal. Firmware and host write it with this one function.
///
/// # Errors
/// Those of `w`.
pub fn write_step(w: &mut dyn core::fmt::Write, step: usize, plan: &Plan<'_>) -> core::fmt::Result {
    write!(
        w,
        "step={} u={:08x},{:08x} cost={:08x} seq={:016x} len={} v={},{}",
        step,
        plan.control.x.to_bits(),
        plan.control.y.to_bits(),
        plan.cost.to_bits(),
        sequence_hash(plan.sequence),
        plan.sequence.len(),
        plan.control.x,
        plan.control.y,
    )
}
