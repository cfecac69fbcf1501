//! `flowmppi anatomy`: why a planner collides, and why it ends far from the goal.
//!
//! For every (planner, robot) asked, the scenarios run as in `flowmppi eval` with their paths
//! recorded. Each episode with a collision is then replayed (the loop is deterministic, so the
//! replay is the same episode; this is checked) keeping the planner's candidates at a few
//! steps before the first collision, and [`classify::collision_facts`] says who moved into
//! whom, how wrong the constant-velocity prediction of that human was, and whether any
//! candidate stayed clear of the humans' true next positions (and of the predicted ones):
//! whether the sampler, the selection or the prediction failed. Each episode that ends more
//! than 0.5 m from its goal gets a cause from [`classify::short_facts`]: blocked by a human at
//! the goal, turned away, stuck, or a detour too long for the episode.
//!
//! Writes `collisions.csv`, `short.csv` and `anatomy.md` (the tables of causes) into `--out`.

pub mod classify;

use crate::eval::cli::{Dynamics, default_threads};
use crate::eval::metrics::Summary;
use crate::eval::runner::{Episode, EpisodeConfig, EvalSpec, Record, run_episode, run_scenarios};
use crate::eval::scenario::{EnvArgs, EnvSource};
use crate::planner_config::PlannerConfigArgs;
use crate::planners;
use anyhow::{Context, Result, ensure};
use classify::{AnatomyParams, CollisionCause, CollisionFacts, Mover, ShortCause, ShortFacts};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `flowmppi anatomy`.
#[derive(clap::Args, Debug)]
pub struct AnatomyArgs {
    #[command(flatten)]
    pub env: EnvArgs,
    /// Robot models, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "unicycle,double-integrator")]
    pub dynamics: Vec<Dynamics>,
    /// Planners, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "cfm,cfm-mppi-star,mppi")]
    pub planner: Vec<String>,
    /// Number of scenarios.
    #[arg(long, default_value_t = 300)]
    pub scenarios: usize,
    /// Runs scenarios K..K+N−1.
    #[arg(long, default_value_t = 0)]
    pub seed_offset: usize,
    /// Worker threads (default: the number of cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Model blob for the CFM planners (default: the shipped model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    #[command(flatten)]
    pub config: PlannerConfigArgs,
    /// Planning steps before the first collision at which the candidates are judged.
    #[arg(long, value_delimiter = ',', default_value = "1,5,10")]
    pub lookback: Vec<usize>,
    /// Instants after a planning step over which a plan must stay clear (10 = 1 s).
    #[arg(long, default_value_t = 10)]
    pub clear_window: usize,
    /// Output directory (created): collisions.csv, short.csv, anatomy.md.
    #[arg(long)]
    pub out: PathBuf,
}

/// One analysed collision.
#[derive(Debug, Clone)]
pub struct CollisionRow {
    /// Planner name.
    pub planner: String,
    /// Robot name.
    pub dynamics: &'static str,
    /// Scenario index.
    pub scenario: usize,
    /// The facts.
    pub facts: CollisionFacts,
}

/// One analysed short episode.
#[derive(Debug, Clone)]
pub struct ShortRow {
    /// Planner name.
    pub planner: String,
    /// Robot name.
    pub dynamics: &'static str,
    /// Scenario index.
    pub scenario: usize,
    /// Whether it also collided.
    pub collision: bool,
    /// The facts.
    pub facts: ShortFacts,
}

/// The analysis of one (planner, robot).
#[derive(Debug, Clone)]
pub struct Anatomy {
    /// Planner name.
    pub planner: String,
    /// Robot name.
    pub dynamics: &'static str,
    /// Episodes run.
    pub episodes: usize,
    /// Its summary line.
    pub summary: Summary,
    /// Every collision.
    pub collisions: Vec<CollisionRow>,
    /// Every episode that ended far from the goal.
    pub short: Vec<ShortRow>,
}

/// Runs and analyses `planner` on `dynamics`.
///
/// # Errors
/// Those of the runner and the planner factory, or a replay that differs from its episode.
#[allow(clippy::too_many_arguments)]
pub fn analyse(
    env: &EnvSource,
    dynamics: Dynamics,
    planner: &str,
    first: usize,
    count: usize,
    threads: usize,
    model: Option<&'static [u8]>,
    config: &crate::planner_config::PlannerConfig,
    lookbacks: &[usize],
    params: &AnatomyParams,
) -> Result<Anatomy> {
    let kind = dynamics.kind();
    let robot = config.robot(planner, kind)?;
    let name = planners::build_with(planner, robot, 0, model, config)?.name();
    let factory = |seed: u64| planners::build_with(planner, robot, seed, model, config);
    let record = |plan_steps| EpisodeConfig {
        record: Record { trajectory: true, plan_steps },
        collision_radius: params.radius_m,
        ..EpisodeConfig::default()
    };
    let spec = EvalSpec { env: env.clone(), robot, first, count, threads, episode: record(Vec::new()), progress: true };
    let episodes = run_scenarios(&spec, &factory)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .stack_size(crate::eval::runner::WORKER_STACK_BYTES)
        .build()
        .context("thread pool")?;
    let collided: Vec<&Episode> = episodes.iter().filter(|e| e.metrics.collision).collect();
    let collisions: Result<Vec<Option<CollisionRow>>> = pool.install(|| {
        collided
            .par_iter()
            .map(|e| {
                let i = e.metrics.scenario;
                let k = e.metrics.first_collision_step.context("collision without a step")?;
                let steps: Vec<usize> = lookbacks.iter().filter_map(|b| k.checked_sub(*b)).collect();
                let mut envi = env.build(i)?;
                let mut p = factory(i as u64)?;
                let again = run_episode(i, envi.as_mut(), robot, p.as_mut(), &record(steps), None);
                let (t0, t1) = (e.trajectory.as_ref(), again.trajectory.as_ref());
                ensure!(
                    t0.map(|t| &t.robot) == t1.map(|t| &t.robot),
                    "scenario {i}: the replay differs from the episode (nondeterminism)"
                );
                let t = t1.context("no trajectory")?;
                Ok(classify::collision_facts(t, k, &t.snapshots, params).map(|facts| CollisionRow {
                    planner: name.to_owned(),
                    dynamics: kind.name(),
                    scenario: i,
                    facts,
                }))
            })
            .collect()
    });
    let collisions = collisions?.into_iter().flatten().collect();
    let short = episodes
        .iter()
        .filter_map(|e| {
            let t = e.trajectory.as_ref()?;
            classify::short_facts(t, params).map(|facts| ShortRow {
                planner: name.to_owned(),
                dynamics: kind.name(),
                scenario: e.metrics.scenario,
                collision: e.metrics.collision,
                facts,
            })
        })
        .collect();
    let metrics: Vec<_> = episodes.iter().map(|e| e.metrics.clone()).collect();
    let summary = Summary::new(env.name(), kind.name(), name, &metrics).with_config(config.label());
    Ok(Anatomy {
        planner: name.to_owned(),
        dynamics: kind.name(),
        episodes: episodes.len(),
        summary,
        collisions,
        short,
    })
}

fn f(x: f32) -> String {
    if x.is_nan() { String::new() } else { format!("{x:.3}") }
}

/// `collisions.csv`: one row per collision (the look-back columns are those of the latest
/// look-back step; `clear_back` is the nearest look-back with a candidate clear of the truth;
/// `lookbacks` lists every look-back as `BACK:candidates/clear_of_truth/clear_of_prediction/
/// chosen_clear_of_truth/chosen_clear_of_prediction:verdict`, space-separated).
pub fn collisions_csv(env: &str, rows: &[CollisionRow]) -> String {
    let mut s = String::from(
        "env,dynamics,planner,scenario,step,dist_m,robot_toward_mps,human_toward_mps,mover,robot_speed_mps,\
         cv_error_1_m,cv_error_10_m,tracked_steps,cause,lookback_step,candidates,clear_of_truth,clear_of_prediction,\
         chosen_clear_of_truth,chosen_clear_of_prediction,clear_back,lookbacks\n",
    );
    for r in rows {
        let c = &r.facts;
        let l = c.lookbacks.first();
        let clear_back = c.lookbacks.iter().find(|l| l.clear_of_truth > 0).map(|l| c.step - l.step);
        let all: Vec<String> = c
            .lookbacks
            .iter()
            .map(|l| {
                format!(
                    "{}:{}/{}/{}/{}/{}:{}",
                    c.step - l.step,
                    l.candidates,
                    l.clear_of_truth,
                    l.clear_of_prediction,
                    l.chosen_clear_of_truth as u8,
                    l.chosen_clear_of_prediction as u8,
                    classify::verdict(l).name()
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "{env},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.dynamics,
            r.planner,
            r.scenario,
            c.step,
            f(c.dist_m),
            f(c.robot_toward_mps),
            f(c.human_toward_mps),
            c.mover.name(),
            f(c.robot_speed_mps),
            f(c.cv_error_1_m),
            f(c.cv_error_10_m),
            c.tracked_steps,
            c.cause.name(),
            l.map_or(String::new(), |l| l.step.to_string()),
            l.map_or(0, |l| l.candidates),
            l.map_or(0, |l| l.clear_of_truth),
            l.map_or(0, |l| l.clear_of_prediction),
            l.is_some_and(|l| l.chosen_clear_of_truth) as u8,
            l.is_some_and(|l| l.chosen_clear_of_prediction) as u8,
            clear_back.map_or(String::new(), |b| b.to_string()),
            all.join(" "),
        );
    }
    s
}

/// `short.csv`: one row per episode that ended far from its goal.
pub fn short_csv(env: &str, rows: &[ShortRow]) -> String {
    let mut s = String::from(
        "env,dynamics,planner,scenario,collision,reach_m,straight_m,path_len_m,closest_m,tail_path_m,human_at_goal_m,cause\n",
    );
    for r in rows {
        let x = &r.facts;
        let _ = writeln!(
            s,
            "{env},{},{},{},{},{:.3},{:.3},{:.3},{:.3},{:.3},{},{}",
            r.dynamics,
            r.planner,
            r.scenario,
            r.collision as u8,
            x.reach_m,
            x.straight_m,
            x.path_len_m,
            x.closest_m,
            x.tail_path_m,
            f(x.human_at_goal_m),
            x.cause.name()
        );
    }
    s
}

fn median(mut v: Vec<f32>) -> f32 {
    v.retain(|x| x.is_finite());
    v.sort_by(f32::total_cmp);
    if v.is_empty() { f32::NAN } else { v[v.len() / 2] }
}

/// The Markdown tables of causes.
pub fn tables(env: &str, runs: &[Anatomy]) -> String {
    let mut s = format!("## Collisions ({env})\n\n");
    s.push_str("| planner | robot | episodes | collisions | robot moved in | human moved in | both |");
    for c in CollisionCause::ALL {
        let _ = write!(s, " {} |", c.name());
    }
    s.push_str(
        " median CV error 0.1 s / 1 s (m) | candidate clear of truth 0.1 s before |\n|---|---|---|---|---|---|---|",
    );
    s.push_str(&"---|".repeat(CollisionCause::ALL.len() + 2));
    s.push('\n');
    for a in runs {
        let c = &a.collisions;
        let movers = |m: Mover| c.iter().filter(|r| r.facts.mover == m).count();
        let _ = write!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            a.planner,
            a.dynamics,
            a.episodes,
            c.len(),
            movers(Mover::Robot),
            movers(Mover::Human),
            movers(Mover::Both)
        );
        for cause in CollisionCause::ALL {
            let _ = write!(s, " {} |", c.iter().filter(|r| r.facts.cause == cause).count());
        }
        let e1 = median(c.iter().map(|r| r.facts.cv_error_1_m).collect());
        let e10 = median(c.iter().map(|r| r.facts.cv_error_10_m).collect());
        let clear = c.iter().filter(|r| r.facts.lookbacks.first().is_some_and(|l| l.clear_of_truth > 0)).count();
        let _ = writeln!(s, " {} / {} | {} of {} |", f(e1), f(e10), clear, c.len());
    }
    let _ = write!(s, "\n## Episodes ending more than 0.5 m from the goal ({env})\n\n");
    s.push_str("| planner | robot | episodes | short | also collided |");
    for c in ShortCause::ALL {
        let _ = write!(s, " {} |", c.name());
    }
    s.push_str(" median reach (m) |\n|---|---|---|---|---|");
    s.push_str(&"---|".repeat(ShortCause::ALL.len() + 1));
    s.push('\n');
    for a in runs {
        let sh = &a.short;
        let _ = write!(
            s,
            "| {} | {} | {} | {} | {} |",
            a.planner,
            a.dynamics,
            a.episodes,
            sh.len(),
            sh.iter().filter(|r| r.collision).count()
        );
        for cause in ShortCause::ALL {
            let _ = write!(s, " {} |", sh.iter().filter(|r| r.facts.cause == cause).count());
        }
        let m = median(sh.iter().map(|r| r.facts.reach_m as f32).collect());
        let _ = writeln!(s, " {} |", f(m));
    }
    s
}

/// Runs `flowmppi anatomy`.
///
/// # Errors
/// Bad arguments, an unknown planner, an environment or output that cannot be made.
pub fn run(a: AnatomyArgs) -> Result<()> {
    ensure!(a.scenarios >= 1, "--scenarios must be at least 1");
    ensure!(!a.lookback.is_empty() && a.lookback.iter().all(|b| *b >= 1), "--lookback steps must be ≥ 1");
    crate::output::check_dir_writable(&a.out)?;
    let threads = a.threads.unwrap_or_else(default_threads);
    let env = EnvSource::from_args(&a.env)?;
    let config = a.config.load()?;
    let needs = a.planner.iter().any(|p| planners::needs_model(p));
    let model = if needs { planners::model_arg(a.model.as_deref())? } else { None };
    let params = AnatomyParams { clear_window: a.clear_window, ..AnatomyParams::default() };
    let mut lookbacks = a.lookback.clone();
    lookbacks.sort_unstable();
    let mut runs = Vec::new();
    for p in &a.planner {
        for d in &a.dynamics {
            let r = analyse(&env, *d, p, a.seed_offset, a.scenarios, threads, model, &config, &lookbacks, &params)?;
            println!("{}", r.summary);
            runs.push(r);
        }
    }
    let all_c: Vec<CollisionRow> = runs.iter().flat_map(|r| r.collisions.clone()).collect();
    let all_s: Vec<ShortRow> = runs.iter().flat_map(|r| r.short.clone()).collect();
    let write = |name: &str, text: String| crate::output::write_atomic(&a.out.join(name), text.as_bytes());
    write("collisions.csv", collisions_csv(env.name(), &all_c))?;
    write("short.csv", short_csv(env.name(), &all_s))?;
    let md = tables(env.name(), &runs);
    write("anatomy.md", md.clone())?;
    print!("{md}");
    Ok(())
}

#[cfg(test)]
mod tests;
