//! The core planners by name, for the command line and the evaluation runner.

use anyhow::{Result, bail};
use flowmppi_core::{Planner, Robot};

/// Planner names accepted by [`build`].
pub const NAMES: &[&str] = &[];

/// Builds the planner called `name` for `robot`, seeded with `seed`.
pub fn build(name: &str, _robot: Robot, _seed: u64) -> Result<Box<dyn Planner + Send>> {
    bail!("unknown planner {name:?}; known: {NAMES:?}")
}
