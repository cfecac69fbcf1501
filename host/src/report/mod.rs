//! `flowmppi report`: the reproduction matrix in one command.
//!
//! The matrix is planners × robots × environments × `--scenarios` scenarios (by default the
//! four shipped planners, both robots, sfm, sfm-noisy, UCY, UCY-clear, SDD and SDD-clear, 300
//! each), or any slice of it. The replay suites are built from `--data` into
//! `OUT/suites/` the first time (the default selection rule, and for the `-clear` suites the
//! rule plus a 0.5 m path clearance, as `flowmppi data build-suite` builds them); a suite
//! file of one's own is `NAME=FILE`. The runs are a [`crate::sweep`] with no grid axis, so
//! they are what a sweep's are: one file per run under `OUT/runs/`, written atomically and
//! skipped on a rerun, rows journalled as scenarios finish, a progress bar per run,
//! `--shard I/N` for a job array and `--merge` to build the outputs from the shards' runs.
//!
//! Outputs in `--out`:
//! - `report.md`: one row per planner, environment and robot: collision % with its Wilson
//!   95 % interval, mean reach (±95 %) and median, the share of episodes ending more than
//!   0.5 m from the goal, mean minimum distance, mean path length, the time per step from
//!   `bench`, and the paper's point (reference.md §9) beside it; then the step-time table;
//! - `front.svg`: the paper's Fig. 6 (collision % against mean reach, one panel per
//!   environment and robot, one marker per planner, the paper's markers beside), and the
//!   sweep's `points.csv` and `summaries.txt`;
//! - `fig7.svg`: the paper's Fig. 7, time per step per planner and robot;
//! - with `--readme FILE`, the section of FILE between [`README_BEGIN`] and [`README_END`]
//!   replaced by a compact table generated from the same results.
//!
//! Step times come from `bench` (the episode of crowd scenario 0 replayed `--bench-iters`
//! times on the calling thread, after every evaluation has finished), never from the busy
//! evaluation runs. They are the one part that is not deterministic: with `--bench-iters 0`
//! the report leaves them out and a merged sharded report equals an unsharded one byte for
//! byte.

use crate::bench::{self, BenchArgs, EpisodeBench};
use crate::data::suite::{self, SuiteRule};
use crate::eval::cli::{Dynamics, default_threads};
use crate::eval::paper;
use crate::planner_config::{PlannerConfig, PlannerConfigArgs};
use crate::planners;
use crate::plot::bars::{Bar, render_bars};
use crate::sweep::{self, PointResult, SweepArgs};
use anyhow::{Context, Result, bail, ensure};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `flowmppi report`.
#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    /// Planners, comma-separated (default: the paper's six).
    #[arg(long, value_delimiter = ',', default_value = "cfm-mppi-star,cfm-mppi,cfm,diff-mppi-star,diff-mppi,mppi")]
    pub planners: Vec<String>,
    /// Environments, comma-separated: `sfm`, `sfm-noisy`, `ucy`, `ucy-clear`, `sdd`,
    /// `sdd-clear`, and outside the default matrix `ucy-entry`, `sdd-entry` (suites built from
    /// `--data`, [`named_suite`]), or `NAME=SUITE_FILE`.
    #[arg(long, value_delimiter = ',', default_value = "sfm,sfm-noisy,ucy,ucy-clear,sdd,sdd-clear")]
    pub envs: Vec<String>,
    /// Robot models, comma-separated.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "unicycle,double-integrator")]
    pub dynamics: Vec<Dynamics>,
    /// Scenarios per cell.
    #[arg(long, default_value_t = 300)]
    pub scenarios: usize,
    /// Runs scenarios K..K+N−1.
    #[arg(long, default_value_t = 0)]
    pub seed_offset: usize,
    /// Planner configuration (default: the built-in default).
    #[arg(long, value_name = "FILE")]
    pub planner_config: Option<PathBuf>,
    /// Model blob for the CFM planners (default: the shipped model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Dataset directory for the UCY and SDD suites (default: ../shared/data when it exists).
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Worker threads per evaluation (default: the number of cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Replays of the bench episode per planner and robot for the step times; 0 leaves the
    /// step times and fig7.svg out (the report is then deterministic).
    #[arg(long, default_value_t = 5)]
    pub bench_iters: usize,
    /// Also rewrite the generated results section of this Markdown file (between the
    /// `<!-- flowmppi report: begin -->` and `<!-- flowmppi report: end -->` lines).
    #[arg(long, value_name = "FILE")]
    pub readme: Option<PathBuf>,
    /// Output directory (created; reused to resume).
    #[arg(long)]
    pub out: PathBuf,
    /// Run only shard `I` of `N` (`I/N`, 0-based) of the evaluations; no outputs are written.
    #[arg(long, value_name = "I/N", conflicts_with = "merge")]
    pub shard: Option<String>,
    /// Run no evaluation: build the outputs from the runs in `--out` (every shard's),
    /// failing when one is missing.
    #[arg(long)]
    pub merge: bool,
    /// An earlier report's (or sweep's) `points.csv` (repeatable): a run it names whose file
    /// is not in `--out/runs/` takes that row's statistics instead of being evaluated
    /// (`crate::sweep::reuse`). Extends a committed report, whose per-scenario runs are not
    /// kept, after a change that leaves some cells' configurations as they were. A reused row
    /// has `points.csv`'s precision (distances to 4 decimals), so report.md's 3-decimal
    /// distances can differ from a fresh run's by one in the last digit.
    #[arg(long, value_name = "POINTS_CSV")]
    pub reuse: Vec<PathBuf>,
}

/// The first line of the generated section of a README.
pub const README_BEGIN: &str = "<!-- flowmppi report: begin -->";
/// The last line of the generated section of a README.
pub const README_END: &str = "<!-- flowmppi report: end -->";

/// One planner's and robot's step times from `bench --episode`.
#[derive(Debug, Clone, PartialEq)]
pub struct StepTiming {
    /// Planner.
    pub planner: String,
    /// Robot.
    pub dynamics: &'static str,
    /// Median over the episode's steps of each step's median over the replays, ms.
    pub median_ms: f64,
    /// 90th percentile over the steps, ms.
    pub p90_ms: f64,
    /// 99th percentile over the steps, ms.
    pub p99_ms: f64,
    /// Slowest step, ms.
    pub max_ms: f64,
    /// The first step (full horizon, cold start), ms.
    pub first_ms: f64,
}

impl StepTiming {
    fn of(b: &EpisodeBench, dynamics: &'static str) -> Self {
        Self {
            planner: b.planner.clone(),
            dynamics,
            median_ms: b.quantile_ms(0.5),
            p90_ms: b.quantile_ms(0.9),
            p99_ms: b.quantile_ms(0.99),
            max_ms: b.quantile_ms(1.0),
            first_ms: b.steps.first().map_or(f64::NAN, |s| s.1),
        }
    }
}

/// What the report's header says about how it was made.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportMeta {
    /// The configuration's label (name and hash).
    pub config: String,
    /// Scenarios per cell and the first one.
    pub scenarios: (usize, usize),
    /// Bench replays (0: no step times), and the SIMD level of the binary.
    pub bench: (usize, &'static str),
}

/// Every replay suite [`named_suite`] knows by name.
pub const NAMED_SUITES: [&str; 6] = ["ucy", "ucy-clear", "ucy-entry", "sdd", "sdd-clear", "sdd-entry"];

/// The dataset (`"ucy"` or `"sdd"`) and selection rule of a named replay suite: `ucy` and
/// `sdd` (the default rule), `*-clear` (the recorded pedestrian keeps 0.5 m from everyone,
/// [`SuiteRule::min_path_clearance`]), `*-entry` (clear, and nobody enters the view within
/// 1 m of the recorded path, [`SuiteRule::min_entry_clearance`]:
/// `results/2026-12-18-entry-clear/`). `None` for any other name.
pub fn named_suite(name: &str) -> Option<(&'static str, SuiteRule)> {
    let i = NAMED_SUITES.iter().position(|n| *n == name)?;
    let (dataset, kind) = NAMED_SUITES[i].split_at(3);
    let rule = match kind {
        "-clear" => SuiteRule { min_path_clearance: 0.5, ..SuiteRule::default() },
        "-entry" => SuiteRule { min_path_clearance: 0.5, min_entry_clearance: 1.0, ..SuiteRule::default() },
        _ => SuiteRule::default(),
    };
    Some((dataset, rule))
}

/// The environment argument of the sweep for `name`: the crowds as they are, the named
/// dataset suites ([`named_suite`]) built into `dir` when missing, `NAME=FILE` as given.
///
/// # Errors
/// An unknown name, or a suite that cannot be built (no data) or written.
pub fn env_arg(name: &str, dir: &Path, data: Option<&Path>) -> Result<String> {
    if name.contains('=') || name == "sfm" || name == "sfm-noisy" {
        return Ok(name.to_owned());
    }
    let Some((dataset, rule)) = named_suite(name) else {
        bail!("--envs {name:?}: expected sfm, sfm-noisy, {} or NAME=SUITE_FILE", NAMED_SUITES.join(", "))
    };
    let path = dir.join(format!("{name}.suite"));
    if !path.exists() {
        let data_dir = crate::data::cli::resolve_data_dir(data.map(Path::to_path_buf))
            .with_context(|| format!("building the {name} suite (pass --data DIR, or NAME=SUITE_FILE)"))?;
        let s = match dataset {
            "ucy" => suite::build_ucy_suite(&data_dir, suite::SUITE_SIZE, &rule)?,
            _ => suite::build_sdd_suite(&data_dir, suite::SUITE_SIZE, &rule)?,
        };
        s.write(&path)?;
        eprintln!("built {}: {} ({})", path.display(), s.counts(), s.selection);
    }
    Ok(format!("{name}={}", path.display()))
}

/// Runs `flowmppi report`.
///
/// # Errors
/// Bad arguments, a suite that cannot be built, a failing evaluation or bench, or output
/// that cannot be written.
pub fn run(a: ReportArgs) -> Result<()> {
    ensure!(!a.planners.is_empty() && !a.envs.is_empty() && !a.dynamics.is_empty(), "an empty slice of the matrix");
    crate::output::check_dir_writable(&a.out.join("suites"))?;
    if let Some(r) = &a.readme {
        // Fail before the work, not after it.
        let text = std::fs::read_to_string(r).with_context(|| format!("reading {}", r.display()))?;
        replace_section(&text, "", r)?;
        crate::output::check_writable(r)?;
    }
    let envs: Vec<String> =
        a.envs.iter().map(|e| env_arg(e, &a.out.join("suites"), a.data.as_deref())).collect::<Result<_>>()?;
    let sweep_args = SweepArgs {
        env: envs,
        replay_velocity_window: 1,
        dynamics: a.dynamics.clone(),
        planner: a.planners.clone(),
        scenarios: a.scenarios,
        seed_offset: a.seed_offset,
        planner_config: a.planner_config.clone(),
        set: Vec::new(),
        variant: Vec::new(),
        model: a.model.clone(),
        threads: Some(a.threads.unwrap_or_else(default_threads)),
        title: "reproduction report".into(),
        out: a.out.clone(),
        shard: a.shard.clone(),
        merge: a.merge,
        reuse: a.reuse.clone(),
    };
    let Some(results) = sweep::run_points(&sweep_args)? else { return Ok(()) };
    let config = match &a.planner_config {
        Some(p) => PlannerConfig::from_file(p)?,
        None => PlannerConfig::builtin(),
    };
    let timings = if a.bench_iters > 0 { bench_all(&a, &config)? } else { Vec::new() };
    let meta = ReportMeta {
        config: config.label().to_string(),
        scenarios: (a.scenarios, a.seed_offset),
        bench: (a.bench_iters, bench::simd_level()),
    };
    let write = |name: &str, text: &str| crate::output::write_atomic(&a.out.join(name), text.as_bytes());
    write("report.md", &render_report(&meta, &results, &timings))?;
    if !timings.is_empty() {
        write("fig7.svg", &render_fig7(&meta, &timings))?;
    }
    if let Some(r) = &a.readme {
        let text = std::fs::read_to_string(r).with_context(|| format!("reading {}", r.display()))?;
        let link = a.out.join("report.md");
        let new = replace_section(&text, &readme_section(&meta, &results, &link.display().to_string()), r)?;
        crate::output::write_atomic(r, new.as_bytes())?;
        eprintln!("rewrote the generated section of {}", r.display());
    }
    eprintln!("wrote {}/report.md{}", a.out.display(), if timings.is_empty() { "" } else { " and fig7.svg" });
    Ok(())
}

/// Times every planner on every robot with `bench --episode` (one core, scenario 0).
fn bench_all(a: &ReportArgs, config: &PlannerConfig) -> Result<Vec<StepTiming>> {
    let model = if a.planners.iter().any(|p| planners::needs_model(p)) {
        planners::model_arg(a.model.as_deref())?
    } else {
        None
    };
    let mut out = Vec::new();
    for d in &a.dynamics {
        for p in &a.planners {
            eprintln!("bench {p} {} ({} replays of scenario 0)", d.kind().name(), a.bench_iters);
            let args = BenchArgs {
                planner: vec![p.clone()],
                dynamics: *d,
                model: None,
                iters: a.bench_iters,
                scenario: 0,
                at_step: 0,
                episode: true,
                out: None,
                svg: None,
                config: PlannerConfigArgs::default(),
            };
            out.push(StepTiming::of(&bench::bench_episode(p, &args, model, config)?, d.kind().name()));
        }
    }
    Ok(out)
}

/// The paper's point for our planner in `env` (`-clear` suites have none).
fn paper_cell(planner: &str, env: &str, dynamics: &str) -> Option<(f64, f64)> {
    paper::points(env, dynamics).into_iter().find(|p| p.planner == Some(planner)).map(|p| (p.collision_pct, p.reach_m))
}

fn timing_of<'a>(timings: &'a [StepTiming], planner: &str, dynamics: &str) -> Option<&'a StepTiming> {
    timings.iter().find(|t| t.planner == planner && t.dynamics == dynamics)
}

/// `report.md` (pure: the same inputs give the same bytes).
pub fn render_report(meta: &ReportMeta, results: &[PointResult], timings: &[StepTiming]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Reproduction report\n");
    let _ = writeln!(
        s,
        "Made by `flowmppi report` with configuration {}, {} scenarios per cell from scenario {}. \
         Collision: share of episodes with any robot–human distance below 0.5 m, with its Wilson \
         95 % interval. Reach: final distance to the goal (m), mean ± its normal 95 % interval, \
         and median. Min dist: mean over episodes of the closest approach to a human (m). Path: \
         mean path length (m). The paper's figures are reference.md §9 (read off its figure; \
         none for the clear suites). Fig. 6 is `front.svg`{}.\n",
        meta.config,
        meta.scenarios.0,
        meta.scenarios.1,
        if timings.is_empty() { "" } else { ", Fig. 7 `fig7.svg`" }
    );
    let _ = writeln!(
        s,
        "| planner | env | robot | collision % [95 %] | reach m mean ±95 % | reach median m | > 0.5 m % | min dist m | path m |{} paper collision % / reach m |",
        if timings.is_empty() { "" } else { " step ms |" }
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|{}---|", if timings.is_empty() { "" } else { "---|" });
    let mut order: Vec<&PointResult> = results.iter().collect();
    // Planner, then environment, then robot, each in the order the results first name them.
    let rank = |f: &dyn Fn(&PointResult) -> String| {
        let mut seen: Vec<String> = Vec::new();
        for r in results {
            let k = f(r);
            if !seen.contains(&k) {
                seen.push(k);
            }
        }
        seen
    };
    let (ps, es, ds) = (rank(&|r| r.planner.clone()), rank(&|r| r.env.clone()), rank(&|r| r.dynamics.to_owned()));
    let pos = |v: &[String], k: &str| v.iter().position(|x| x == k).unwrap_or(usize::MAX);
    order.sort_by_key(|r| (pos(&ps, &r.planner), pos(&es, &r.env), pos(&ds, r.dynamics)));
    for r in order {
        let st = r.stats;
        let time = if timings.is_empty() {
            String::new()
        } else {
            timing_of(timings, &r.planner, r.dynamics).map_or(" – |".into(), |t| format!(" {:.2} |", t.median_ms))
        };
        let paper = paper_cell(&r.planner, &r.env, r.dynamics).map_or("–".into(), |(c, m)| format!("{c} / {m}"));
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.2} [{:.2}, {:.2}] | {:.3} ±{:.3} | {:.3} | {:.1} | {:.3} | {:.2} |{time} {paper} |",
            r.planner,
            r.env,
            r.dynamics,
            st.collision_pct.0,
            st.collision_pct.1,
            st.collision_pct.2,
            st.reach_m.0,
            (st.reach_ci95_m.1 - st.reach_ci95_m.0) / 2.0,
            st.reach_m.1,
            st.reach_over_pct.0,
            st.min_dist_path_m.0,
            st.min_dist_path_m.1,
        );
    }
    if !timings.is_empty() {
        let _ = writeln!(
            s,
            "\n## Time per step (Fig. 7)\n\n`bench --episode` on crowd scenario 0: every step of the episode \
             (horizon 80 down to 1), {} replays on one core ({}), each step's time the median over the \
             replays; run after the evaluations, on a machine that may be shared, so compare ratios.\n",
            meta.bench.0, meta.bench.1
        );
        let _ = writeln!(s, "| planner | robot | median ms | p90 ms | p99 ms | max ms | first step ms |");
        let _ = writeln!(s, "|---|---|---|---|---|---|---|");
        for t in timings {
            let _ = writeln!(
                s,
                "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} |",
                t.planner, t.dynamics, t.median_ms, t.p90_ms, t.p99_ms, t.max_ms, t.first_ms
            );
        }
    }
    s
}

/// `fig7.svg`: the step times as grouped bars.
pub fn render_fig7(meta: &ReportMeta, timings: &[StepTiming]) -> String {
    let bars: Vec<Bar> = timings
        .iter()
        .map(|t| Bar { group: t.planner.clone(), label: t.dynamics.into(), median_ms: t.median_ms, p90_ms: t.p90_ms })
        .collect();
    let title = format!("time per planning step, one core ({}), {} replays of scenario 0", meta.bench.1, meta.bench.0);
    render_bars(&title, "ms per step", &bars)
}

/// The README's generated section: collision % / mean reach m per planner, one row per
/// environment and robot, the paper's CFM-MPPI* beside them.
pub fn readme_section(meta: &ReportMeta, results: &[PointResult], report_path: &str) -> String {
    let mut planners: Vec<&str> = Vec::new();
    let mut cells: Vec<(&str, &str)> = Vec::new();
    for r in results {
        if !planners.contains(&r.planner.as_str()) {
            planners.push(&r.planner);
        }
        if !cells.contains(&(r.env.as_str(), r.dynamics)) {
            cells.push((&r.env, r.dynamics));
        }
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Generated by `flowmppi report` ({}, {} scenarios per cell): collision % / mean reach m; \
         the full table with intervals is {report_path}.\n",
        meta.config, meta.scenarios.0
    );
    let _ = writeln!(s, "| env | robot | {} | paper CFM-MPPI* |", planners.join(" | "));
    let _ = writeln!(s, "|---|---|{}---|", "---|".repeat(planners.len()));
    for (env, d) in cells {
        let row: Vec<String> = planners
            .iter()
            .map(|p| {
                results.iter().find(|r| r.planner == *p && r.env == env && r.dynamics == d).map_or("–".into(), |r| {
                    let st = r.stats;
                    format!("{:.2} / {:.3}", st.collision_pct.0, st.reach_m.0)
                })
            })
            .collect();
        let paper = paper_cell("cfm-mppi-star", env, d).map_or("–".into(), |(c, m)| format!("{c} / {m}"));
        let _ = writeln!(s, "| {env} | {d} | {} | {paper} |", row.join(" | "));
    }
    s
}

/// `text` with the lines between [`README_BEGIN`] and [`README_END`] replaced by `section`.
///
/// # Errors
/// The markers are missing, repeated or out of order (the file is named).
pub fn replace_section(text: &str, section: &str, file: &Path) -> Result<String> {
    let begin: Vec<usize> = text.match_indices(README_BEGIN).map(|m| m.0).collect();
    let end: Vec<usize> = text.match_indices(README_END).map(|m| m.0).collect();
    match (begin.as_slice(), end.as_slice()) {
        ([b], [e]) if b < e => {
            let head_end = b + README_BEGIN.len();
            let mut out = String::with_capacity(text.len() + section.len());
            out.push_str(&text[..head_end]);
            out.push('\n');
            out.push_str(section);
            if !section.is_empty() && !section.ends_with('\n') {
                out.push('\n');
            }
            out.push_str(&text[*e..]);
            Ok(out)
        }
        _ => bail!(
            "{}: expected one line {README_BEGIN:?} followed by one line {README_END:?} around the generated section",
            file.display()
        ),
    }
}

#[cfg(test)]
mod tests;
