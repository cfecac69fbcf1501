//! `flowmppi eval`: closed-loop evaluation of one planner on one robot model over many
//! scenarios; one CSV row per scenario, then the summary line, printed last on stdout.

use super::csv::RowLabels;
use super::journal::Journal;
use super::metrics::{DEFAULT_DEADLINE_MS, Summary};
use super::runner::{EpisodeConfig, EvalSpec, RunControl, run_scenarios_with};
use super::scenario::{EnvArgs, EnvSource};
use crate::output::interrupt;
use crate::planner_config::PlannerConfigArgs;
use crate::planners;
use anyhow::{Result, ensure};
use flowmppi_core::RobotKind;
use std::path::PathBuf;

/// Robot models on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Dynamics {
    /// `(x, y, θ)` with controls `(v, ω)`.
    Unicycle,
    /// `(p, v)` with acceleration controls.
    DoubleIntegrator,
    /// `p += u·dt`.
    SingleIntegrator,
}

impl Dynamics {
    /// The core's tag.
    pub fn kind(self) -> RobotKind {
        match self {
            Dynamics::Unicycle => RobotKind::Unicycle,
            Dynamics::DoubleIntegrator => RobotKind::DoubleIntegrator,
            Dynamics::SingleIntegrator => RobotKind::SingleIntegrator,
        }
    }
}

/// Arguments of `flowmppi eval`.
#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    pub env: EnvArgs,
    /// Robot model.
    #[arg(long, value_enum)]
    pub dynamics: Dynamics,
    /// Planner name (see `planners::NAMES`).
    #[arg(long)]
    pub planner: String,
    /// Number of scenarios.
    #[arg(long, default_value_t = 300)]
    pub scenarios: usize,
    /// Output CSV, one row per scenario, sorted. Rows are journalled to `OUT.partial` as
    /// scenarios finish; the file itself appears, whole, when the run ends.
    #[arg(long)]
    pub out: PathBuf,
    /// Continue an interrupted run from `OUT.partial` (same arguments): finished scenarios
    /// are kept, the rest run, and the file equals an uninterrupted run's.
    #[arg(long)]
    pub resume: bool,
    /// Runs scenarios K..K+N−1 (each scenario is seeded by its own index).
    #[arg(long, default_value_t = 0)]
    pub seed_offset: usize,
    /// Worker threads (default: the number of cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Planning deadline in ms; slower steps count as deadline misses.
    #[arg(long, default_value_t = DEFAULT_DEADLINE_MS)]
    pub deadline_ms: f64,
    /// Leave the timing columns out of the CSV (a file identical from run to run).
    #[arg(long)]
    pub no_timing: bool,
    /// Model blob for the CFM planners (default: the shipped model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    #[command(flatten)]
    pub config: PlannerConfigArgs,
}

/// The default worker count: the number of cores.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

/// Runs `flowmppi eval`.
///
/// # Errors
/// Bad arguments, an unknown planner, an environment that cannot be built, or I/O.
pub fn run(a: EvalArgs) -> Result<()> {
    ensure!(a.scenarios >= 1, "--scenarios must be at least 1");
    ensure!(a.deadline_ms.is_finite() && a.deadline_ms > 0.0, "--deadline-ms must be a positive number");
    let threads = a.threads.unwrap_or_else(default_threads);
    ensure!(threads >= 1, "--threads must be at least 1");
    let kind = a.dynamics.kind();
    crate::output::check_writable(&a.out)?;
    let env = EnvSource::from_args(&a.env)?;
    let model = if planners::needs_model(&a.planner) { planners::model_arg(a.model.as_deref())? } else { None };
    let config = a.config.load()?;
    // Fail early (before any thread starts) on an unknown planner name or a bad configuration.
    let robot = config.robot(&a.planner, kind)?;
    let name = planners::build_with(&a.planner, robot, 0, model, &config)?.name();
    let spec = EvalSpec {
        env,
        robot,
        first: a.seed_offset,
        count: a.scenarios,
        threads,
        episode: EpisodeConfig { deadline_ms: a.deadline_ms, ..EpisodeConfig::default() },
        progress: true,
    };
    let planner = a.planner.clone();
    let label = config.label().clone();
    let labels = RowLabels { env: spec.env.name(), dynamics: kind.name(), planner: name, config: &label };
    let range = spec.first..spec.first + spec.count;
    let journal = Journal::open(&a.out, labels, !a.no_timing, a.resume, range)?;
    if !journal.resumed().is_empty() {
        eprintln!(
            "resuming: {} of {} scenarios are in {}; the summary's step times cover the scenarios run now",
            journal.resumed().len(),
            spec.count,
            journal.path().display()
        );
    }
    let factory = move |seed: u64| planners::build_with(&planner, robot, seed, model, &config);
    interrupt::install();
    let append = |e: &super::runner::Episode| journal.append(&e.metrics);
    let ctl = RunControl { skip: Some(journal.resumed()), on_finish: Some(&append), stop: Some(interrupt::flag()) };
    let episodes = run_scenarios_with(&spec, &factory, &ctl)?;
    if interrupt::requested() {
        let done = journal.resumed().len() + episodes.len();
        anyhow::bail!(
            "interrupted: {done} of {} scenarios are kept in {}; run the same command with --resume to finish",
            spec.count,
            journal.path().display()
        );
    }
    // Resumed rows come back with their per-episode quantiles only, so the summary pools the
    // step times of the episodes run now.
    let metrics = journal.finish(episodes.into_iter().map(|e| e.metrics).collect())?;
    eprintln!("wrote {} rows to {}", metrics.len(), a.out.display());
    let errors: usize = metrics.iter().map(|m| m.planner_errors).sum();
    if errors > 0 {
        eprintln!("warning: {errors} planner errors (the robot stopped on those steps)");
    }
    println!("{}", Summary::new(spec.env.name(), kind.name(), name, &metrics).with_config(&label));
    Ok(())
}
