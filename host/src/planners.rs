//! The core planners by name, for the command line and the evaluation runner.
//!
//! Every planner is built at the paper's sizes (horizon capacity 80, up to 32 humans, 200
//! guided samples and up to K* = 10 modes for the CFM planners), or with `size = "mcu"` at
//! the microcontroller's (the core's `CfmMcu` and `MppiMcu`: 16 humans, 40 guided samples,
//! K* ≤ 4, the int8 model), with the settings of a [`PlannerConfig`] (the built-in default
//! unless a file is given).

use crate::planner_config::PlannerConfig;
use crate::planner_config::schema::SizeKey;
use anyhow::{Context, Result, bail, ensure};
use flowmppi_core::goal_hold::GoalHold;
use flowmppi_core::safety::{SafetyFilter, SafetyFiltered};
use flowmppi_core::{
    Planner, Robot,
    planner::{CfmMcu, CfmPlanner, MppiMcu, MppiPlanner, Refinement},
    prior::Field,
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

/// Refined modes K* of the microcontroller configuration ([`flowmppi_core::planner::CfmMcu`]).
pub const MCU_MODES: usize = 4;

/// Planner names accepted by [`build`]. `diff-mppi` and `diff-mppi-star` are the paper's
/// diffusion baselines: CFM-MPPI and CFM-MPPI* with the prior swapped for an x0-predicting
/// diffusion model sampled by DDIM (reference §7).
pub const NAMES: &[&str] = &["mppi", "cfm", "cfm-mppi", "cfm-mppi-star", "diff-mppi", "diff-mppi-star"];

/// `true` for planners that need a model (a flow field or a diffusion model).
pub fn needs_model(name: &str) -> bool {
    name.starts_with("cfm") || is_diffusion(name)
}

/// `true` for the diffusion baselines (a diffusion model, DDIM sampling).
pub fn is_diffusion(name: &str) -> bool {
    name.starts_with("diff-")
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
        None => Ok(shipped_model_for(SizeKey::Paper)),
    }
}

/// The model a command's `--model` names: the blob of `path`, or `None` without one, so that
/// each planner takes the shipped model of its size (the f32 `mlp-h128` at the paper size,
/// the int8 one at `size = "mcu"`).
///
/// # Errors
/// As [`load_model`].
pub fn model_arg(path: Option<&Path>) -> Result<Option<&'static [u8]>> {
    path.map(|p| load_model(Some(p))).transpose()
}

/// The shipped model a CFM planner of `size` takes without `--model`: the f32 `mlp-h128`
/// ([`flowmppi_models::default_model`]) at the paper size, its int8 twin
/// ([`flowmppi_models::mcu_model`], what the firmware embeds) at `size = "mcu"`.
pub fn shipped_model_for(size: SizeKey) -> &'static [u8] {
    match size {
        SizeKey::Paper => flowmppi_models::default_model(),
        SizeKey::Mcu => flowmppi_models::mcu_model(),
    }
}

/// The shipped model planner `name` of `size` takes without `--model`: the diffusion
/// baselines take `mlp-h128-ddpm` (f32 at the paper size, int8 at `mcu`), the others
/// [`shipped_model_for`].
pub fn shipped_model_of(name: &str, size: SizeKey) -> &'static [u8] {
    match (is_diffusion(name), size) {
        (true, SizeKey::Paper) => flowmppi_models::diffusion_model(),
        (true, SizeKey::Mcu) => flowmppi_models::diffusion_mcu_model(),
        (false, s) => shipped_model_for(s),
    }
}

/// Builds the planner called `name` for `robot` in the built-in default configuration,
/// seeded with `seed`; the CFM planners use the shipped default model.
///
/// # Errors
/// An unknown name, or a planner that cannot be built.
pub fn build(name: &str, robot: Robot, seed: u64) -> Result<Box<dyn Planner + Send>> {
    build_with(name, robot, seed, None, &PlannerConfig::builtin())
}

/// Where the CFM planners' model frame points (`--frame`, shorthand for `--set frame=…`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FrameArg {
    /// +x along the robot's heading (direction of motion, or the goal when at rest).
    Heading,
    /// World axes, positions only translated.
    World,
}

impl FrameArg {
    /// The value of the `frame` key.
    pub const fn key(self) -> &'static str {
        match self {
            FrameArg::Heading => "heading",
            FrameArg::World => "world",
        }
    }
}

/// Which sequence warm-starts the next step (`--warm-from`, shorthand for `--set warm.source=…`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum WarmArg {
    /// The winning CFM sample before refinement (the reference code).
    Cfm,
    /// The MPPI-refined plan (the paper's text).
    Refined,
    /// No warm start: every step samples cold.
    None,
}

impl WarmArg {
    /// The value of the `warm.source` key.
    pub const fn key(self) -> &'static str {
        match self {
            WarmArg::Cfm => "cfm",
            WarmArg::Refined => "refined",
            WarmArg::None => "none",
        }
    }
}

/// Builds the planner called `name` for `robot` in configuration `config`; the CFM planners
/// use `model` (a blob) or, when `None`, the shipped default model. `robot` must be the
/// configuration's robot ([`PlannerConfig::robot`]: the reference model with the file's
/// `dynamics` keys), the one the simulated or real robot is.
///
/// # Errors
/// An unknown name, an invalid configuration (the key is named), a robot model other than the
/// configuration's, or a model that does not load.
pub fn build_with(
    name: &str,
    robot: Robot,
    seed: u64,
    model: Option<&'static [u8]>,
    config: &PlannerConfig,
) -> Result<Box<dyn Planner + Send>> {
    if !NAMES.contains(&name) {
        bail!("unknown planner {name:?}; known: {NAMES:?}");
    }
    let settings = config.settings(name, robot.kind())?;
    ensure!(
        robot == settings.robot(robot.kind()),
        "the robot model given ({robot:?}) is not the one configuration {} sets ({:?}); build it with PlannerConfig::robot",
        config.label().name,
        settings.robot(robot.kind())
    );
    let mut planner = build_planner(name, robot, seed, model, &settings)?;
    if settings.goal_hold.is_on() {
        planner = Box::new(
            GoalHold::<_, { flowmppi_core::HORIZON }>::new(planner, robot, settings.goal_hold)
                .map_err(|e| anyhow::anyhow!("goal hold: {e}"))?,
        );
    }
    if settings.safety.enabled {
        let filter =
            SafetyFilter::for_robot(robot, settings.safety).map_err(|e| anyhow::anyhow!("safety filter: {e}"))?;
        planner = Box::new(SafetyFiltered::<_, { flowmppi_core::HORIZON }>::new(planner, filter));
    }
    if settings.anytime.is_on() {
        planner = Box::new(crate::anytime::Anytime::new(planner, settings.anytime));
    }
    Ok(planner)
}

/// The refinement of a sampling planner of [`NAMES`] (`None`: plain MPPI, which has no
/// sampler, or a name that is not a planner).
pub fn refinement_of(name: &str) -> Option<Refinement> {
    match name {
        "cfm" => Some(Refinement::None),
        "cfm-mppi" | "diff-mppi" => Some(Refinement::Joint),
        "cfm-mppi-star" | "diff-mppi-star" => Some(Refinement::ModeSelective),
        _ => None,
    }
}

fn build_planner(
    name: &str,
    robot: Robot,
    seed: u64,
    model: Option<&'static [u8]>,
    settings: &crate::planner_config::schema::Settings,
) -> Result<Box<dyn Planner + Send>> {
    let mcu = settings.size == SizeKey::Mcu;
    let Some(refinement) = refinement_of(name) else {
        if mcu {
            return Ok(Box::new(MppiMcu::new(robot, settings.mppi_planner(), seed)));
        }
        let cfg = settings.mppi_planner();
        return Ok(Box::new(MppiPlanner::<HOST_MAX_HUMANS, { flowmppi_core::HORIZON }>::new(robot, cfg, seed)));
    };
    let blob = model.unwrap_or_else(|| shipped_model_of(name, settings.size));
    let field = Field::from_blob(blob).map_err(|e| anyhow::anyhow!("model blob: {e}"))?;
    let cfg = settings.cfm(refinement);
    if mcu {
        let mut slot = Box::<CfmMcu<'static>>::new_uninit();
        CfmMcu::new_in(&mut slot, field, robot, cfg, seed).map_err(|e| anyhow::anyhow!("building {name}: {e}"))?;
        // SAFETY: as below.
        return Ok(unsafe { slot.assume_init() });
    }
    // Built in place on the heap: the paper-configuration planner is ~0.7 MB, too much to
    // pass through a thread's stack.
    let mut slot = Box::<PaperCfmPlanner>::new_uninit();
    PaperCfmPlanner::new_in(&mut slot, field, robot, cfg, seed).map_err(|e| anyhow::anyhow!("building {name}: {e}"))?;
    // SAFETY: `new_in` returned `Ok`, and it returns `Ok` only after writing a whole planner
    // into `slot` (`MaybeUninit::write`).
    let planner = unsafe { slot.assume_init() };
    Ok(planner)
}

#[cfg(test)]
mod tests {
    use super::*;
    use flowmppi_core::RobotKind;

    #[test]
    fn every_name_builds_with_the_shipped_model() {
        for name in NAMES {
            let p = build(name, RobotKind::DoubleIntegrator.model(), 1).unwrap();
            assert_eq!(p.name(), *name);
        }
        assert!(build("nope", RobotKind::Unicycle.model(), 1).is_err());
    }

    #[test]
    fn a_model_of_the_wrong_objective_is_refused_with_its_reason() {
        let robot = RobotKind::Unicycle.model();
        let cfg = PlannerConfig::builtin();
        let flow = Some(flowmppi_models::default_model());
        let diffusion = Some(flowmppi_models::diffusion_model());
        for (name, model) in [("diff-mppi-star", flow), ("cfm-mppi-star", diffusion), ("cfm", diffusion)] {
            let e = build_with(name, robot, 1, model, &cfg).err().map(|e| format!("{e:#}")).unwrap_or_default();
            assert!(e.contains("another objective"), "{name}: {e}");
        }
        // A warm start asked of a diffusion planner names the key.
        let warm = cfg.with_set("planner.diff-mppi.warm.source=cfm").unwrap();
        let e = build_with("diff-mppi", robot, 1, None, &warm).err().map(|e| format!("{e:#}")).unwrap_or_default();
        assert!(e.contains("warm.source"), "{e}");
    }
}
