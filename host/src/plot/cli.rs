//! `flowmppi plot`: runs one episode and writes it as an SVG.

use super::episode::{PlotOptions, render_svg};
use crate::eval::cli::Dynamics;
use crate::eval::runner::{EpisodeConfig, Record, run_episode};
use crate::eval::scenario::{EnvArgs, EnvSource};
use crate::planner_config::PlannerConfigArgs;
use crate::planners;
use anyhow::{Context, Result};
use std::path::PathBuf;

/// Arguments of `flowmppi plot`.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    #[command(flatten)]
    pub env: EnvArgs,
    /// Robot model.
    #[arg(long, value_enum)]
    pub dynamics: Dynamics,
    /// Planner name.
    #[arg(long)]
    pub planner: String,
    /// Scenario index (its seed).
    #[arg(long, default_value_t = 0)]
    pub scenario: usize,
    /// Steps at which to draw the planned sequence, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0,20,40")]
    pub steps: Vec<usize>,
    /// Output SVG.
    #[arg(long)]
    pub out: PathBuf,
    /// Model blob for the CFM planners (default: the shipped model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    #[command(flatten)]
    pub config: PlannerConfigArgs,
}

/// Runs `flowmppi plot`.
///
/// # Errors
/// Bad arguments, an unknown planner, an environment that cannot be built, or I/O.
pub fn run(a: PlotArgs) -> Result<()> {
    let kind = a.dynamics.kind();
    crate::output::check_writable(&a.out)?;
    let source = EnvSource::from_args(&a.env)?;
    let mut env = source.build(a.scenario)?;
    let model = if planners::needs_model(&a.planner) { planners::model_arg(a.model.as_deref())? } else { None };
    let config = a.config.load()?;
    let robot = config.robot(&a.planner, kind)?;
    let mut planner = planners::build_with(&a.planner, robot, a.scenario as u64, model, &config)?;
    let cfg = EpisodeConfig { record: Record { trajectory: true, plan_steps: a.steps.clone() }, ..Default::default() };
    let ep = run_episode(a.scenario, env.as_mut(), robot, planner.as_mut(), &cfg, None);
    let m = &ep.metrics;
    let title = format!(
        "{} / {} / {} — scenario {}: reach {:.2} m, min dist {:.2} m{}",
        source.name(),
        kind.name(),
        planner.name(),
        a.scenario,
        m.reach_m,
        m.min_dist_m,
        if m.collision { ", COLLISION" } else { "" }
    );
    let traj = ep.trajectory.context("the runner recorded no trajectory")?;
    let svg = render_svg(&traj, &PlotOptions { title, ..Default::default() });
    crate::output::write_atomic(&a.out, svg.as_bytes())?;
    eprintln!("wrote {}", a.out.display());
    Ok(())
}
