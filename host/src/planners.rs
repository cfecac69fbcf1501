//! The core planners by name, for the command line and the evaluation runner.
//!
//! Every planner is built in the paper configuration: horizon 80 (shrinking to the episode
//! end), reference costs, 2,000 MPPI rollouts for "mppi", 200 guided samples and K* = 10
//! modes of 200 rollouts for the CFM planners.

use anyhow::{Context, Result, bail};
use flowmppi_core::{
    Planner, Robot,
    field::Field,
    planner::{CfmPlanner, CfmPlannerConfig, FrameAxis, MppiPlanner, MppiPlannerConfig, Refinement, WarmSource},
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

/// Where the CFM planners' model frame points (`--frame`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum FrameArg {
    /// +x along the robot's heading (direction of motion, or the goal when at rest).
    #[default]
    Heading,
    /// World axes, positions only translated.
    World,
}

/// Which sequence warm-starts the next step (`--warm-from`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum WarmArg {
    /// The winning CFM sample before refinement (the reference code).
    #[default]
    Cfm,
    /// The MPPI-refined plan (the paper's text).
    Refined,
    /// No warm start: every step samples cold.
    None,
}

/// Options of the CFM planners that the command line exposes; the defaults are the
/// reference behaviour (and our heading-aligned frame).
#[derive(Debug, Clone, Copy, PartialEq, clap::Args)]
pub struct CfmOptions {
    /// Model-frame axis of the CFM planners.
    #[arg(long, value_enum, default_value_t = FrameArg::Heading)]
    pub frame: FrameArg,
    /// Warm-start source of the CFM planners.
    #[arg(long, value_enum, default_value_t = WarmArg::Cfm)]
    pub warm_from: WarmArg,
    /// Flow time the warm start begins at (0.8 in the reference; 0 starts from pure noise).
    /// The warm schedule is then this time followed by the cold schedule's later times.
    #[arg(long, default_value_t = 0.8)]
    pub warm_tau: f32,
}

impl Default for CfmOptions {
    fn default() -> Self {
        Self { frame: FrameArg::Heading, warm_from: WarmArg::Cfm, warm_tau: 0.8 }
    }
}

impl CfmOptions {
    /// Applies these options to a CFM planner configuration.
    ///
    /// # Errors
    /// A warm-start time outside [0, 1).
    pub fn apply(&self, cfg: &mut CfmPlannerConfig) -> Result<()> {
        cfg.axis = match self.frame {
            FrameArg::Heading => FrameAxis::Heading,
            FrameArg::World => FrameAxis::World,
        };
        cfg.warm = match self.warm_from {
            WarmArg::Cfm => Some(WarmSource::CfmSample),
            WarmArg::Refined => Some(WarmSource::Refined),
            WarmArg::None => None,
        };
        anyhow::ensure!((0.0..1.0).contains(&self.warm_tau), "--warm-tau must lie in [0, 1)");
        if self.warm_tau != 0.8 {
            let mut sched = heapless::Vec::new();
            let _ = sched.push(self.warm_tau);
            for &t in cfg.sampler.cold_schedule.iter().filter(|&&t| t > self.warm_tau) {
                let _ = sched.push(t);
            }
            cfg.sampler.warm_schedule = sched;
        }
        Ok(())
    }
}

/// Builds the planner called `name`; the CFM planners use `model` (a blob) or, when `None`,
/// the shipped default model.
pub fn build_with_model(
    name: &str,
    robot: Robot,
    seed: u64,
    model: Option<&'static [u8]>,
) -> Result<Box<dyn Planner + Send>> {
    build_with_options(name, robot, seed, model, &CfmOptions::default())
}

/// [`build_with_model`] with the CFM planners' options.
pub fn build_with_options(
    name: &str,
    robot: Robot,
    seed: u64,
    model: Option<&'static [u8]>,
    options: &CfmOptions,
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
    let mut cfg = CfmPlannerConfig::reference(robot.kind(), refinement);
    options.apply(&mut cfg)?;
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
    fn warm_tau_builds_the_warm_schedule_from_the_cold_one() {
        let mut cfg = CfmPlannerConfig::reference(RobotKind::Unicycle, Refinement::ModeSelective);
        let reference = cfg.sampler.warm_schedule.clone();
        CfmOptions::default().apply(&mut cfg).unwrap();
        assert_eq!(cfg.sampler.warm_schedule, reference, "the default is the reference");
        CfmOptions { warm_tau: 0.5, ..CfmOptions::default() }.apply(&mut cfg).unwrap();
        assert_eq!(&cfg.sampler.warm_schedule[..], &[0.5, 0.8, 0.85, 0.9, 0.92, 0.94, 0.96, 0.98, 1.0]);
        assert!(CfmOptions { warm_tau: 1.0, ..CfmOptions::default() }.apply(&mut cfg).is_err());
        CfmOptions { frame: FrameArg::World, warm_from: WarmArg::None, warm_tau: 0.8 }.apply(&mut cfg).unwrap();
        assert_eq!((cfg.axis, cfg.warm), (FrameAxis::World, None));
    }

    #[test]
    fn every_name_builds_with_the_shipped_model() {
        for name in NAMES {
            let p = build(name, RobotKind::DoubleIntegrator.model(), 1).unwrap();
            assert_eq!(p.name(), *name);
        }
        assert!(build("nope", RobotKind::Unicycle.model(), 1).is_err());
    }
}
