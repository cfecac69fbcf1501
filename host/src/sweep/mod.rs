//! `flowmppi sweep`: a grid of planner settings evaluated on the same scenarios, and the
//! safety–progress front it traces.
//!
//! Each `--set KEY=V1,V2,…` is an axis of the grid (one value: a fixed override); keys joined
//! by `+` move together (`--set cost.goal_weight+cost.terminal_weight=0.1,0.6`). Each
//! `--variant "KEY=VALUE;KEY=VALUE"` is one alternative point (one lever at a time, say); the
//! variants are crossed with the grid. Every point
//! of the grid × planner × robot × environment is one evaluation of the scenarios
//! `K..K+N−1`, written atomically to `runs/` under the SHA-256 of what decides its result (the
//! resolved configuration of that planner and robot, the environment, the scenarios and the
//! model), so a rerun skips what is done, and points that resolve to the same settings (say,
//! a sampler weight for plain MPPI) run once. Within a point, rows are journalled as
//! scenarios finish (`runs/….csv.partial`, see `eval::journal`): an interrupted sweep (Ctrl-C
//! stops it after the running scenarios) resumes mid-point.
//!
//! Outputs in `--out`: `points.csv` (one row per point and cell, with the Wilson 95 %
//! interval of the collision rate and the reach tail), `summaries.txt` (one line each) and
//! `front.svg` (collision % against mean reach, one panel per environment and robot, one
//! colour per planner, the paper's points beside them).

use crate::eval::cli::{Dynamics, default_threads};
use crate::eval::csv::{RowLabels, RowOutcome, read_outcomes};
use crate::eval::journal::Journal;
use crate::eval::metrics::{quantile, wilson95};
use crate::eval::paper;
use crate::eval::runner::{Episode, EpisodeConfig, EvalSpec, RunControl, run_scenarios_with};
use crate::eval::scenario::{EnvSource, replay_label};
use crate::output::interrupt;
use crate::planner_config::PlannerConfig;
use crate::plot::front::{FrontPanel, FrontPoint, FrontSeries, render_front};
use crate::{data::suite, env::SfmParams, planners};
use anyhow::{Context, Result, bail, ensure};
use sha2::{Digest, Sha256};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Arguments of `flowmppi sweep`.
#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// Environments, comma-separated: `sfm`, `sfm-noisy`, or `NAME=SUITE_FILE` for a replay
    /// suite labelled NAME (e.g. `ucy-clear=ucy-clear.suite`).
    #[arg(long, value_delimiter = ',', default_value = "sfm")]
    pub env: Vec<String>,
    /// Replay suites only: observed velocities differenced over up to this many steps of
    /// 0.1 s (see `flowmppi eval --replay-velocity-window`); the labels become `NAME-vwK`.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=40))]
    pub replay_velocity_window: u16,
    /// Robot models, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "unicycle,double-integrator")]
    pub dynamics: Vec<Dynamics>,
    /// Planners, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "cfm-mppi-star")]
    pub planner: Vec<String>,
    /// Scenarios per evaluation.
    #[arg(long, default_value_t = 300)]
    pub scenarios: usize,
    /// Runs scenarios K..K+N−1.
    #[arg(long, default_value_t = 0)]
    pub seed_offset: usize,
    /// The configuration the grid varies (default: the built-in default).
    #[arg(long, value_name = "FILE")]
    pub planner_config: Option<PathBuf>,
    /// A grid axis `KEY[+KEY…]=V1,V2,…` (commas inside `[…]` belong to the value); repeatable.
    #[arg(long = "set", value_name = "KEY=VALUES")]
    pub set: Vec<String>,
    /// One alternative point, `KEY=VALUE;KEY=VALUE` (empty: the base itself); repeatable.
    /// The variants, in order, form one more axis of the grid (the slowest), for lists of
    /// settings that are not a product, such as one lever at a time.
    #[arg(long, value_name = "KEY=VALUE;…")]
    pub variant: Vec<String>,
    /// Model blob for the CFM planners (default: the shipped model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Worker threads per evaluation (default: the number of cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Title of the front plot.
    #[arg(long, default_value = "safety–progress front")]
    pub title: String,
    /// Output directory (created; reused to resume).
    #[arg(long)]
    pub out: PathBuf,
    /// Run only shard `I` of `N` (`I/N`, 0-based): every N-th evaluation of the fixed job
    /// order, starting at the I-th, for a batch scheduler's job array. Shards share `--out`
    /// (or copy their `runs/` into one); then `--merge` writes the outputs.
    #[arg(long, value_name = "I/N", conflicts_with = "merge")]
    pub shard: Option<String>,
    /// Run nothing: write points.csv, summaries.txt and front.svg from the runs in `--out`,
    /// failing when one is missing. The result equals an unsharded run's, byte for byte.
    #[arg(long)]
    pub merge: bool,
    /// An earlier sweep's or report's `points.csv` (repeatable): a run it names whose file is
    /// not in `--out/runs/` takes that row's statistics instead of being evaluated
    /// ([`reuse`]; the run file's name holds the key of what decides its result). For
    /// extending a committed report whose per-scenario runs are not kept. A reused row has
    /// `points.csv`'s precision: its points.csv row is the same text, a summary line's or
    /// front's rounding of it can differ from a fresh run's in the last digit.
    #[arg(long, value_name = "POINTS_CSV")]
    pub reuse: Vec<PathBuf>,
}

/// Parses `--shard I/N`.
///
/// # Errors
/// Not two integers with `I < N`.
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let parsed = s.split_once('/').and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)));
    match parsed {
        Some((i, n)) if n >= 1 && i < n => Ok((i, n)),
        _ => bail!("--shard {s:?}: expected I/N with 0 <= I < N, e.g. 0/4"),
    }
}

/// One axis of the grid: keys that move together and their values.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Axis {
    /// The keys.
    pub keys: Vec<String>,
    /// The values, as written.
    pub values: Vec<String>,
}

/// Splits at commas outside brackets and quotes.
pub fn split_values(s: &str) -> Vec<String> {
    let (mut out, mut cur, mut depth, mut quoted) = (Vec::new(), String::new(), 0i32, false);
    for ch in s.chars() {
        match ch {
            '"' => quoted = !quoted,
            '[' if !quoted => depth += 1,
            ']' if !quoted => depth -= 1,
            ',' if depth == 0 && !quoted => {
                out.push(cur.trim().to_owned());
                cur.clear();
                continue;
            }
            _ => {}
        }
        cur.push(ch);
    }
    out.push(cur.trim().to_owned());
    out
}

/// Parses `KEY[+KEY…]=V1,V2,…`.
///
/// # Errors
/// No `=`, an empty key or an empty value.
pub fn parse_axis(s: &str) -> Result<Axis> {
    let (k, v) = s.split_once('=').with_context(|| format!("--set {s:?}: expected KEY=V1,V2,…"))?;
    let keys: Vec<String> = k.split('+').map(|x| x.trim().to_owned()).collect();
    ensure!(keys.iter().all(|k| !k.is_empty()), "--set {s:?}: empty key");
    let values = split_values(v);
    ensure!(values.iter().all(|v| !v.is_empty()), "--set {s:?}: empty value");
    Ok(Axis { keys, values })
}

/// The grid's points, the first axis varying slowest; each point is its `KEY=VALUE` overrides.
pub fn grid(axes: &[Axis]) -> Vec<Vec<String>> {
    let mut points = vec![Vec::new()];
    for a in axes {
        points = points
            .into_iter()
            .flat_map(|p| {
                a.values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.extend(a.keys.iter().map(|k| format!("{k}={v}")));
                    q
                })
            })
            .collect();
    }
    points
}

/// An environment of the sweep.
#[derive(Debug, Clone)]
pub struct SweepEnv {
    /// Its label.
    pub name: String,
    /// Where its scenarios come from.
    pub source: EnvSource,
    /// What identifies its scenarios (the suite file's SHA-256, or the crowd's name).
    pub identity: String,
}

/// Parses `sfm`, `sfm-noisy` or `NAME=SUITE_FILE`, a replay suite's observed velocities
/// differenced over up to `velocity_window` steps (1: the reported protocol; otherwise the
/// label is `NAME-vwK` and the identity says so).
///
/// # Errors
/// An unknown name or an unreadable suite.
pub fn parse_env(s: &str, velocity_window: usize) -> Result<SweepEnv> {
    match s.split_once('=') {
        None => match s {
            "sfm" => Ok(SweepEnv {
                name: s.into(),
                source: EnvSource::Sfm { name: "sfm", params: SfmParams::default() },
                identity: s.into(),
            }),
            "sfm-noisy" => Ok(SweepEnv {
                name: s.into(),
                source: EnvSource::Sfm { name: "sfm-noisy", params: SfmParams::noisy() },
                identity: s.into(),
            }),
            _ => bail!("--env {s:?}: expected sfm, sfm-noisy or NAME=SUITE_FILE"),
        },
        Some((name, file)) => {
            let bytes = std::fs::read(file).with_context(|| format!("reading suite {file}"))?;
            let suite = suite::read_suite(Path::new(file)).with_context(|| format!("reading suite {file}"))?;
            // One label per environment for the whole process: leaked, like the model blob.
            let label = replay_label(Box::leak(name.to_owned().into_boxed_str()), velocity_window);
            let mut identity = hex(&Sha256::digest(&bytes));
            if velocity_window > 1 {
                identity.push_str(&format!(";velocity_window={velocity_window}"));
            }
            Ok(SweepEnv {
                name: label.into(),
                source: EnvSource::Replay { name: label, suite: Arc::new(suite), velocity_window },
                identity,
            })
        }
    }
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

/// One row of `points.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct PointResult {
    /// Point number in grid order.
    pub point: usize,
    /// Its overrides, `;`-joined.
    pub sets: String,
    /// Environment label.
    pub env: String,
    /// Robot.
    pub dynamics: &'static str,
    /// Planner.
    pub planner: String,
    /// The run file (relative to the output directory).
    pub run: String,
    /// The statistics of its outcomes (of the run file, or of a reused `points.csv` row).
    pub stats: PointStats,
}

/// The statistics of a point's outcomes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointStats {
    /// Episodes.
    pub n: usize,
    /// Episodes with a collision.
    pub collisions: usize,
    /// Collision rate and its Wilson 95 % interval, percent.
    pub collision_pct: (f64, f64, f64),
    /// Mean and median reaching distance, metres.
    pub reach_m: (f64, f64),
    /// Normal-approximation 95 % interval of the mean reach, `mean ± 1.96·sd/√n`, metres.
    pub reach_ci95_m: (f64, f64),
    /// Share of episodes ending more than 0.5 m and more than 2 m from the goal, percent.
    pub reach_over_pct: (f64, f64),
    /// Mean minimum distance (over episodes with humans) and mean path length, metres.
    pub min_dist_path_m: (f64, f64),
}

impl PointStats {
    /// The statistics of `rows`.
    pub fn of(rows: &[RowOutcome]) -> Self {
        let n = rows.len();
        let k = rows.iter().filter(|r| r.collision).count();
        let (lo, hi) = wilson95(k, n);
        let nf = n.max(1) as f64;
        let mut reach: Vec<f64> = rows.iter().map(|r| r.reach_m).collect();
        reach.sort_by(f64::total_cmp);
        let mean = |v: &mut dyn Iterator<Item = f64>| {
            let (s, c) = v.fold((0.0, 0usize), |(s, c), x| (s + x, c + 1));
            if c == 0 { f64::NAN } else { s / c as f64 }
        };
        let reach_mean = mean(&mut reach.iter().copied());
        let var = reach.iter().map(|r| (r - reach_mean).powi(2)).sum::<f64>() / (n.max(2) - 1) as f64;
        let half = 1.96 * (var / nf).sqrt();
        Self {
            n,
            collisions: k,
            collision_pct: (100.0 * k as f64 / nf, 100.0 * lo, 100.0 * hi),
            reach_m: (reach_mean, quantile(&reach, 0.5)),
            reach_ci95_m: (reach_mean - half, reach_mean + half),
            reach_over_pct: (
                100.0 * reach.iter().filter(|r| **r > 0.5).count() as f64 / nf,
                100.0 * reach.iter().filter(|r| **r > 2.0).count() as f64 / nf,
            ),
            min_dist_path_m: (
                mean(&mut rows.iter().map(|r| r.min_dist_m).filter(|d| d.is_finite())),
                mean(&mut rows.iter().map(|r| r.path_len_m)),
            ),
        }
    }
}

/// The header of `points.csv`.
pub const POINTS_HEADER: &str = "point,sets,env,dynamics,planner,scenarios,collisions,collision_pct,collision_lo_pct,\
collision_hi_pct,reach_mean_m,reach_lo_m,reach_hi_m,reach_median_m,reach_over_0_5_pct,reach_over_2_pct,min_dist_mean_m,path_len_mean_m,run";

/// One `points.csv` row.
pub fn points_row(p: &PointResult) -> String {
    let s = p.stats;
    format!(
        "{},\"{}\",{},{},{},{},{},{:.2},{:.2},{:.2},{:.4},{:.4},{:.4},{:.4},{:.2},{:.2},{:.4},{:.4},{}",
        p.point,
        p.sets.replace('"', "\"\""),
        p.env,
        p.dynamics,
        p.planner,
        s.n,
        s.collisions,
        s.collision_pct.0,
        s.collision_pct.1,
        s.collision_pct.2,
        s.reach_m.0,
        s.reach_ci95_m.0,
        s.reach_ci95_m.1,
        s.reach_m.1,
        s.reach_over_pct.0,
        s.reach_over_pct.1,
        s.min_dist_path_m.0,
        s.min_dist_path_m.1,
        p.run
    )
}

/// The summary line of a point.
pub fn summary_line(p: &PointResult) -> String {
    let s = p.stats;
    format!(
        "point={} env={} dynamics={} planner={} scenarios={} collision_pct={:.2} collision_ci95=[{:.2},{:.2}] \
         reach_m={:.3} reach_ci95=[{:.3},{:.3}] reach_median_m={:.3} reach_over_0.5_pct={:.1} set={}",
        p.point,
        p.env,
        p.dynamics,
        p.planner,
        s.n,
        s.collision_pct.0,
        s.collision_pct.1,
        s.collision_pct.2,
        s.reach_m.0,
        s.reach_ci95_m.0,
        s.reach_ci95_m.1,
        s.reach_m.1,
        s.reach_over_pct.0,
        if p.sets.is_empty() { "-" } else { &p.sets }
    )
}

/// The front panels of `results`, one per environment and robot, in first-seen order.
pub fn panels(results: &[PointResult]) -> Vec<FrontPanel> {
    let mut cells: Vec<(String, &'static str)> = Vec::new();
    for r in results {
        if !cells.iter().any(|c| c.0 == r.env && c.1 == r.dynamics) {
            cells.push((r.env.clone(), r.dynamics));
        }
    }
    cells
        .into_iter()
        .map(|(env, dynamics)| {
            let mut series: Vec<FrontSeries> = Vec::new();
            for r in results.iter().filter(|r| r.env == env && r.dynamics == dynamics) {
                let s = r.stats;
                let point = FrontPoint {
                    label: r.point.to_string(),
                    collision_pct: s.collision_pct.0,
                    interval_pct: (s.collision_pct.1, s.collision_pct.2),
                    reach_m: s.reach_m.0,
                };
                match series.iter_mut().find(|x| x.planner == r.planner) {
                    Some(x) => x.points.push(point),
                    None => series.push(FrontSeries { planner: r.planner.clone(), points: vec![point] }),
                }
            }
            let title = format!("{env} / {dynamics}");
            FrontPanel { title, series, paper: paper::points(&env, dynamics) }
        })
        .collect()
}

/// Runs `flowmppi sweep`.
///
/// # Errors
/// Bad arguments, a point whose configuration is invalid (before anything runs), a failing
/// evaluation, or output that cannot be written.
pub fn run(a: SweepArgs) -> Result<()> {
    run_points(&a).map(|_| ())
}

/// Runs `flowmppi sweep` and returns its points in job order (`None` for a `--shard` run,
/// which writes no outputs).
///
/// # Errors
/// As [`run`].
pub fn run_points(a: &SweepArgs) -> Result<Option<Vec<PointResult>>> {
    ensure!(a.scenarios >= 1, "--scenarios must be at least 1");
    crate::output::check_dir_writable(&a.out.join("runs"))?;
    let threads = a.threads.unwrap_or_else(default_threads);
    let base = match &a.planner_config {
        Some(p) => PlannerConfig::from_file(p)?,
        None => PlannerConfig::builtin(),
    };
    let axes: Vec<Axis> = a.set.iter().map(|s| parse_axis(s)).collect::<Result<_>>()?;
    let mut points = grid(&axes);
    if !a.variant.is_empty() {
        let variants: Vec<Vec<String>> = a
            .variant
            .iter()
            .map(|v| v.split(';').map(str::trim).filter(|x| !x.is_empty()).map(str::to_owned).collect())
            .collect();
        points = variants
            .iter()
            .flat_map(|v| {
                points.iter().map(move |p| {
                    let mut q = v.clone();
                    q.extend(p.iter().cloned());
                    q
                })
            })
            .collect();
    }
    let window = usize::from(a.replay_velocity_window);
    let envs: Vec<SweepEnv> = a.env.iter().map(|e| parse_env(e, window)).collect::<Result<_>>()?;
    let needs = a.planner.iter().any(|p| planners::needs_model(p));
    let model = if needs { planners::model_arg(a.model.as_deref())? } else { None };
    // Every configuration resolved before anything runs, so a bad point fails at once.
    let mut jobs = Vec::new();
    for (i, sets) in points.iter().enumerate() {
        let mut cfg = base.clone();
        for s in sets {
            cfg = cfg.with_set(s)?;
        }
        for env in &envs {
            for d in &a.dynamics {
                for p in &a.planner {
                    let kind = d.kind();
                    planners::build_with(p, cfg.robot(p, kind)?, 0, model, &cfg)?;
                    let resolved = cfg.resolved_toml(p, kind)?;
                    // The blob the planners use (the planner's shipped one without --model). Plain
                    // MPPI uses none but records the flow model's when the sweep has a planner
                    // that needs one, as before the diffusion planners, so that the committed
                    // runs keep their keys.
                    let size = cfg.settings(p, kind)?.size;
                    let shipped = if planners::is_diffusion(p) {
                        planners::shipped_model_of(p, size)
                    } else {
                        planners::shipped_model_for(size)
                    };
                    let used = model.or_else(|| needs.then_some(shipped));
                    let model_id = used.map_or_else(|| "none".to_owned(), |m| hex(&Sha256::digest(m)));
                    let key = format!(
                        "{resolved}\nplanner={p}\ndynamics={}\nenv={}\nscenarios={}+{}\nmodel={model_id}\n",
                        kind.name(),
                        env.identity,
                        a.seed_offset,
                        a.scenarios
                    );
                    let id = &hex(&Sha256::digest(key.as_bytes()))[..16];
                    let run = format!("runs/{}_{}_{p}_{id}.csv", env.name, kind.name());
                    jobs.push((i, sets.join(";"), env, *d, p.clone(), cfg.clone(), run));
                }
            }
        }
    }
    let total = jobs.len();
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    // Shards split the distinct runs (points that resolve alike share one), in job order.
    let mut ordinal: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    for j in &jobs {
        let next = ordinal.len();
        ordinal.entry(j.6.clone()).or_insert(next);
    }
    let reused = reuse::read_points(&a.reuse)?;
    interrupt::install();
    let mut results: Vec<PointResult> = Vec::new();
    for (n, (point, sets, env, d, planner, cfg, run)) in jobs.into_iter().enumerate() {
        let kind = d.kind();
        let path = a.out.join(&run);
        if let Some((i, k)) = shard
            && ordinal[&run] % k != i
        {
            continue;
        }
        let from_points = if path.exists() { None } else { reused.get(&run).copied() };
        if a.merge && !path.exists() && from_points.is_none() {
            bail!(
                "--merge: {} is missing (point {point} {} {} {planner}); run its shard first",
                path.display(),
                env.name,
                kind.name()
            );
        }
        if from_points.is_some() {
            eprintln!("[{}/{total}] point {point} {} {} {planner}: reused ({run})", n + 1, env.name, kind.name());
        } else if !path.exists() {
            eprintln!("[{}/{total}] point {point} {} {} {planner}: {}", n + 1, env.name, kind.name(), sets);
            let robot = cfg.robot(&planner, kind)?;
            let spec = EvalSpec {
                env: env.source.clone(),
                robot,
                first: a.seed_offset,
                count: a.scenarios,
                threads,
                episode: EpisodeConfig::default(),
                progress: true,
            };
            let factory = |seed: u64| planners::build_with(&planner, robot, seed, model, &cfg);
            let labels = RowLabels { env: &env.name, dynamics: kind.name(), planner: &planner, config: cfg.label() };
            // The point's rows are journalled as scenarios finish; a rerun resumes from them.
            let journal = Journal::open(&path, labels, false, true, a.seed_offset..a.seed_offset + a.scenarios)?;
            let append = |e: &Episode| journal.append(&e.metrics);
            let ctl =
                RunControl { skip: Some(journal.resumed()), on_finish: Some(&append), stop: Some(interrupt::flag()) };
            let eps = run_scenarios_with(&spec, &factory, &ctl)?;
            if interrupt::requested() {
                bail!("interrupted: rerun the same command to resume (finished points and scenarios are kept)");
            }
            journal.finish(eps.into_iter().map(|e| e.metrics).collect())?;
        }
        let stats = match from_points {
            Some(s) => s,
            None => PointStats::of(&read_outcomes(&path)?),
        };
        let r = PointResult { point, sets, env: env.name.clone(), dynamics: kind.name(), planner, run, stats };
        println!("{}", summary_line(&r));
        results.push(r);
    }
    if let Some((i, k)) = shard {
        eprintln!(
            "shard {i}/{k}: {} of {total} evaluations done; run --merge once every shard has finished",
            results.len()
        );
        return Ok(None);
    }
    let mut csv = String::from(POINTS_HEADER);
    csv.push('\n');
    let mut lines = String::new();
    for r in &results {
        csv.push_str(&points_row(r));
        csv.push('\n');
        let _ = writeln!(lines, "{}", summary_line(r));
    }
    let write =
        |name: &str, text: &str| -> Result<()> { crate::output::write_atomic(&a.out.join(name), text.as_bytes()) };
    write("points.csv", &csv)?;
    write("summaries.txt", &lines)?;
    let title = format!("{} — {} scenarios from {}, base {}", a.title, a.scenarios, a.seed_offset, base.label());
    write("front.svg", &render_front(&title, &panels(&results)))?;
    eprintln!("wrote {}/points.csv, summaries.txt and front.svg", a.out.display());
    Ok(Some(results))
}

pub mod reuse;

#[cfg(test)]
mod tests;
