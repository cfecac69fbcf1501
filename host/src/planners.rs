//! The core planners by name, for the command line and the evaluation runner.

use anyhow::{Result, bail};
use flowmppi_core::{
    Planner, Robot,
    planner::{MppiPlanner, MppiPlannerConfig},
};

/// Most humans a host planner keeps (the nearest ones); the simulated crowd has 20.
pub const HOST_MAX_HUMANS: usize = 32;

/// Planner names accepted by [`build`].
pub const NAMES: &[&str] = &["mppi"];

/// Builds the planner called `name` for `robot`, seeded with `seed`, in the paper
/// configuration (horizon 80, reference costs and sample counts).
pub fn build(name: &str, robot: Robot, seed: u64) -> Result<Box<dyn Planner + Send>> {
    match name {
        "mppi" => Ok(Box::new(MppiPlanner::<HOST_MAX_HUMANS, { flowmppi_core::HORIZON }>::new(
            robot,
            MppiPlannerConfig::reference(robot.kind()),
            seed,
        ))),
        _ => bail!("unknown planner {name:?}; known: {NAMES:?}"),
    }
}
