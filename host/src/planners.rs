//! The core planners by name, for the command line and the evaluation runner.
//!
//! Every planner is built in the paper configuration: horizon 80 (shrinking to the episode
//! end), reference costs, 2,000 MPPI rollouts for "mppi", 200 guided samples and K* = 10
//! modes of 200 rollouts for the CFM planners.

use anyhow::{Context, Result, bail};
use flowmppi_core::{
    Planner, Robot,
    field::Field,
    planner::{CfmPlanner, CfmPlannerConfig, MppiPlanner, MppiPlannerConfig, Refinement},
};
use std::path::Path;

/// Most humans a host planner keeps (the nearest ones); the simulated crowd has 20.
pub const HOST_MAX_HUMANS: usize = 32;
/// Guided samples of the paper configuration (5 blocks of 40).
pub const PAPER_SAMPLES: usize = 200;
/// Refined modes K* of the paper configuration.
pub const PAPER_MODES: usize = 10;
/// Field scratch of the host planners, in floats (enough for every shipped model at L = 80).
pub const HOST_FIELD_SCRATCH: usize = 32 * 1024;

/// The paper-configuration CFM planner on the host.
pub type PaperCfmPlanner = CfmPlanner<
    Field<'static>,
    HOST_MAX_HUMANS,
    PAPER_SAMPLES,
    { flowmppi_core::HORIZON },
    PAPER_MODES,
    HOST_FIELD_SCRATCH,
>;

/// Planner names accepted by [`build`].
pub const NAMES: &[&str] = &["mppi", "cfm", "cfm-mppi", "cfm-mppi-star"];

/// `true` for planners that need a velocity-field model.
pub fn needs_model(name: &str) -> bool {
    name.starts_with("cfm")
}

/// The model blob for `path`, or the shipped default model when `path` is `None`.
///
/// A blob read from a file is leaked so that planners can borrow it for the whole run
/// (one allocation per process, shared by every scenario).
pub fn load_model(path: Option<&Path>) -> Result<&'static [u8]> {
    match path {
        Some(p) => {
            let bytes = std::fs::read(p).with_context(|| format!("reading model {}", p.display()))?;
            Field::from_blob(&bytes).map_err(|e| anyhow::anyhow!("{}: not a valid model blob: {e}", p.display()))?;
            Ok(Box::leak(bytes.into_boxed_slice()))
        }
        None => match shipped_default() {
            Some(b) => Ok(b),
            None => bail!("no model is shipped in models/; pass --model FILE"),
        },
    }
}

/// The shipped default: the f32 blob of the first shipped MLP, else of the first model.
pub fn shipped_default() -> Option<&'static [u8]> {
    let all = flowmppi_models::ALL;
    all.iter().find(|m| m.0.starts_with("mlp")).or(all.first()).map(|m| m.2)
}

/// Builds the planner called `name` for `robot`, seeded with `seed`; the CFM planners use
/// the shipped default model.
pub fn build(name: &str, robot: Robot, seed: u64) -> Result<Box<dyn Planner + Send>> {
    build_with_model(name, robot, seed, None)
}

/// Builds the planner called `name`; the CFM planners use `model` (a blob) or, when `None`,
/// the shipped default model.
pub fn build_with_model(
    name: &str,
    robot: Robot,
    seed: u64,
    model: Option<&'static [u8]>,
) -> Result<Box<dyn Planner + Send>> {
    let refinement = match name {
        "mppi" => {
            let cfg = MppiPlannerConfig::reference(robot.kind());
            return Ok(Box::new(MppiPlanner::<HOST_MAX_HUMANS, { flowmppi_core::HORIZON }>::new(robot, cfg, seed)));
        }
        "cfm" => Refinement::None,
        "cfm-mppi" => Refinement::Joint,
        "cfm-mppi-star" => Refinement::ModeSelective,
        _ => bail!("unknown planner {name:?}; known: {NAMES:?}"),
    };
    let blob = match model {
        Some(b) => b,
        None => load_model(None)?,
    };
    let field = Field::from_blob(blob).map_err(|e| anyhow::anyhow!("model blob: {e}"))?;
    let cfg = CfmPlannerConfig::reference(robot.kind(), refinement);
    let planner = PaperCfmPlanner::new(field, robot, cfg, seed).map_err(|e| anyhow::anyhow!("building {name}: {e}"))?;
    Ok(boxed(planner))
}

/// Moves a large planner to the heap. The paper-configuration CFM planner is ~0.7 MB; a
/// worker thread's stack must hold it once while it is built (the runner uses 16 MiB).
fn boxed<P: Planner + Send + 'static>(p: P) -> Box<dyn Planner + Send> {
    Box::new(p)
}
