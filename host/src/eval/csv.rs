//! One CSV row per scenario.
//!
//! Columns: `scenario, env, dynamics, planner, steps, collision (0/1), first_collision_step
//! (empty if none), collision_steps, reach_m, min_dist_m (inf without humans), path_len_m,
//! step_ms_median, step_ms_p99, step_ms_max, deadline_misses, anytime_cuts (steps whose
//! anytime budget cut work), planner_errors,
//! safety_interventions, warm_restarts (steps that sampled cold because the warm start ran
//! into a human's prediction), kept_plans (steps whose plan was the previous one, kept as a
//! candidate), braking_plans (steps whose plan was the braking plan, kept as a candidate),
//! goal_plans (steps whose plan was the goal plan, kept as a candidate), held_steps (steps at
//! which the goal hold braked at the goal),
//! reached_step (first instant within 0.3 m of the goal, empty if
//! never), drift_after_reach_m (NaN if never reached), config,
//! config_sha256, config_set` (the planner configuration: file name, first 16 hex digits of
//! its SHA-256, `--set` overrides joined by `;`). Floats are
//! written in Rust's shortest round-trip form. The timing columns ([`TIMING_COLUMNS`]) vary
//! from run to run; everything else is a deterministic function of the scenario index.

use super::metrics::EpisodeMetrics;
use crate::planner_config::ConfigLabel;
use anyhow::{Context, Result};
use std::io::Write;
use std::path::Path;

/// Every column, in order.
pub const COLUMNS: &[&str] = &[
    "scenario",
    "env",
    "dynamics",
    "planner",
    "steps",
    "collision",
    "first_collision_step",
    "collision_steps",
    "reach_m",
    "min_dist_m",
    "path_len_m",
    "step_ms_median",
    "step_ms_p99",
    "step_ms_max",
    "deadline_misses",
    "anytime_cuts",
    "planner_errors",
    "safety_interventions",
    "warm_restarts",
    "kept_plans",
    "braking_plans",
    "goal_plans",
    "held_steps",
    "reached_step",
    "drift_after_reach_m",
    "config",
    "config_sha256",
    "config_set",
];

/// The columns that depend on wall-clock time.
pub const TIMING_COLUMNS: &[&str] =
    &["step_ms_median", "step_ms_p99", "step_ms_max", "deadline_misses", "anytime_cuts"];

/// Labels written into every row.
#[derive(Debug, Clone, Copy)]
pub struct RowLabels<'a> {
    /// Environment name.
    pub env: &'a str,
    /// Robot model name.
    pub dynamics: &'a str,
    /// Planner name.
    pub planner: &'a str,
    /// The planner configuration.
    pub config: &'a ConfigLabel,
}

/// Which of [`COLUMNS`] a file has: all, or all but [`TIMING_COLUMNS`].
pub fn columns(timing: bool) -> Vec<&'static str> {
    COLUMNS.iter().copied().filter(|c| timing || !TIMING_COLUMNS.contains(c)).collect()
}

/// The fields of one row, in [`columns`]`(timing)` order.
pub fn row_fields(labels: RowLabels<'_>, e: &EpisodeMetrics, timing: bool) -> Vec<String> {
    let all = [
        e.scenario.to_string(),
        labels.env.to_owned(),
        labels.dynamics.to_owned(),
        labels.planner.to_owned(),
        e.steps.to_string(),
        u8::from(e.collision).to_string(),
        e.first_collision_step.map(|s| s.to_string()).unwrap_or_default(),
        e.collision_steps.to_string(),
        e.reach_m.to_string(),
        e.min_dist_m.to_string(),
        e.path_len_m.to_string(),
        e.step_ms_median.to_string(),
        e.step_ms_p99.to_string(),
        e.step_ms_max.to_string(),
        e.deadline_misses.to_string(),
        e.anytime_cuts.to_string(),
        e.planner_errors.to_string(),
        e.safety_interventions.to_string(),
        e.warm_restarts.to_string(),
        e.kept_plans.to_string(),
        e.braking_plans.to_string(),
        e.goal_plans.to_string(),
        e.held_steps.to_string(),
        e.reached_step.map(|s| s.to_string()).unwrap_or_default(),
        e.drift_after_reach_m.to_string(),
        labels.config.name.clone(),
        labels.config.sha256.clone(),
        labels.config.sets.clone(),
    ];
    all.into_iter().zip(COLUMNS).filter(|(_, c)| timing || !TIMING_COLUMNS.contains(c)).map(|(v, _)| v).collect()
}

/// Writes the header and one row per episode; with `timing == false` the timing columns are
/// left out (a file that must be identical from run to run).
///
/// # Errors
/// I/O errors.
pub fn write_rows<W: Write>(w: W, labels: RowLabels<'_>, episodes: &[EpisodeMetrics], timing: bool) -> Result<()> {
    let mut wr = ::csv::Writer::from_writer(w);
    wr.write_record(columns(timing))?;
    for e in episodes {
        wr.write_record(row_fields(labels, e, timing))?;
    }
    wr.flush()?;
    Ok(())
}

/// [`write_rows`] into the file at `path`, atomically (see [`crate::output`]): `path` is
/// either the old file or the whole new one.
///
/// # Errors
/// The file cannot be created, written or renamed.
pub fn write_file(path: &Path, labels: RowLabels<'_>, episodes: &[EpisodeMetrics], timing: bool) -> Result<()> {
    crate::output::write_atomic_with(path, |w| write_rows(w, labels, episodes, timing))
}

/// One row read back whole (see [`parse_row`]): the metrics, with `step_ms` empty (a file
/// keeps the per-episode quantiles, not every step; without timing columns they are NaN and
/// the misses 0), and the label fields as written.
#[derive(Debug, Clone, PartialEq)]
pub struct ParsedRow {
    /// The episode's metrics.
    pub metrics: EpisodeMetrics,
    /// `env, dynamics, planner, config, config_sha256, config_set`.
    pub labels: [String; 6],
}

/// Parses one record of a file with header `header` ([`columns`] of either kind); `at` names
/// the file and line in errors.
///
/// # Errors
/// A missing column or a field that does not parse, quoted.
pub fn parse_row(header: &::csv::StringRecord, rec: &::csv::StringRecord, at: &str) -> Result<ParsedRow> {
    let get = |name: &str| -> Result<&str> {
        let c = header.iter().position(|h| h == name).with_context(|| format!("{at}: no column {name:?}"))?;
        rec.get(c).with_context(|| format!("{at}: no {name} field"))
    };
    let int = |name: &str| -> Result<usize> {
        let v = get(name)?;
        v.parse().with_context(|| format!("{at}: {name} {v:?} is not a count"))
    };
    let num = |name: &str| -> Result<f64> {
        let v = get(name)?;
        v.parse().with_context(|| format!("{at}: {name} {v:?} is not a number"))
    };
    let timing = header.iter().any(|h| h == "step_ms_median");
    let opt_num = |name: &str| if timing { num(name) } else { Ok(f64::NAN) };
    let first = get("first_collision_step")?;
    let metrics = EpisodeMetrics {
        scenario: int("scenario")?,
        steps: int("steps")?,
        collision: match get("collision")? {
            "1" => true,
            "0" => false,
            v => anyhow::bail!("{at}: collision {v:?} is not 0 or 1"),
        },
        first_collision_step: if first.is_empty() {
            None
        } else {
            Some(first.parse().with_context(|| format!("{at}: first_collision_step {first:?} is not a step"))?)
        },
        collision_steps: int("collision_steps")?,
        reach_m: num("reach_m")?,
        min_dist_m: num("min_dist_m")?,
        path_len_m: num("path_len_m")?,
        step_ms: Vec::new(),
        step_ms_median: opt_num("step_ms_median")?,
        step_ms_p99: opt_num("step_ms_p99")?,
        step_ms_max: opt_num("step_ms_max")?,
        deadline_misses: if timing { int("deadline_misses")? } else { 0 },
        // Files written before anytime budgets existed have no such column.
        anytime_cuts: if timing && header.iter().any(|h| h == "anytime_cuts") { int("anytime_cuts")? } else { 0 },
        planner_errors: int("planner_errors")?,
        // Files written before the safety filter existed have no such column.
        safety_interventions: if header.iter().any(|h| h == "safety_interventions") {
            int("safety_interventions")?
        } else {
            0
        },
        // Files written before the adaptive warm start existed have no such column.
        warm_restarts: if header.iter().any(|h| h == "warm_restarts") { int("warm_restarts")? } else { 0 },
        // Files written before the kept plan existed have no such column.
        kept_plans: if header.iter().any(|h| h == "kept_plans") { int("kept_plans")? } else { 0 },
        // Files written before the braking plan existed have no such column.
        braking_plans: if header.iter().any(|h| h == "braking_plans") { int("braking_plans")? } else { 0 },
        // Files written before the goal plan existed have no such column.
        goal_plans: if header.iter().any(|h| h == "goal_plans") { int("goal_plans")? } else { 0 },
        // Files written before the goal hold existed have no such column.
        held_steps: if header.iter().any(|h| h == "held_steps") { int("held_steps")? } else { 0 },
        reached_step: match header.iter().any(|h| h == "reached_step").then(|| get("reached_step")).transpose()? {
            None | Some("") => None,
            Some(v) => Some(v.parse().with_context(|| format!("{at}: reached_step {v:?} is not a step"))?),
        },
        drift_after_reach_m: if header.iter().any(|h| h == "drift_after_reach_m") {
            num("drift_after_reach_m")?
        } else {
            f64::NAN
        },
    };
    let labels = ["env", "dynamics", "planner", "config", "config_sha256", "config_set"]
        .map(|c| get(c).map(str::to_owned))
        .into_iter()
        .collect::<Result<Vec<_>>>()?;
    Ok(ParsedRow { metrics, labels: labels.try_into().expect("six labels") })
}

/// The outcome columns of one row, read back (everything a front or a table needs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowOutcome {
    /// Scenario index.
    pub scenario: usize,
    /// Whether it collided.
    pub collision: bool,
    /// Reaching distance, m.
    pub reach_m: f64,
    /// Minimum robot–human distance, m.
    pub min_dist_m: f64,
    /// Path length, m.
    pub path_len_m: f64,
}

/// Reads the outcome columns of a file [`write_rows`] wrote (with or without timing).
///
/// # Errors
/// I/O, a missing column, or a field that does not parse (file and line named).
pub fn read_outcomes(path: &Path) -> Result<Vec<RowOutcome>> {
    let mut rd = ::csv::Reader::from_path(path).with_context(|| format!("cannot open {}", path.display()))?;
    let header = rd.headers().with_context(|| format!("{}: no header", path.display()))?.clone();
    let col = |name: &str| {
        header.iter().position(|h| h == name).with_context(|| format!("{}: no column {name:?}", path.display()))
    };
    let (sc, co, re, mi, pl) =
        (col("scenario")?, col("collision")?, col("reach_m")?, col("min_dist_m")?, col("path_len_m")?);
    let mut out = Vec::new();
    for (i, rec) in rd.records().enumerate() {
        let line = i + 2;
        let rec = rec.with_context(|| format!("{}:{line}", path.display()))?;
        let get = |c: usize, name: &str| -> Result<&str> {
            rec.get(c).with_context(|| format!("{}:{line}: no {name} field", path.display()))
        };
        let num = |c: usize, name: &str| -> Result<f64> {
            let v = get(c, name)?;
            v.parse().with_context(|| format!("{}:{line}: {name} {v:?} is not a number", path.display()))
        };
        let scenario = get(sc, "scenario")?;
        out.push(RowOutcome {
            scenario: scenario
                .parse()
                .with_context(|| format!("{}:{line}: scenario {scenario:?} is not an index", path.display()))?,
            collision: match get(co, "collision")? {
                "1" => true,
                "0" => false,
                v => anyhow::bail!("{}:{line}: collision {v:?} is not 0 or 1", path.display()),
            },
            reach_m: num(re, "reach_m")?,
            min_dist_m: num(mi, "min_dist_m")?,
            path_len_m: num(pl, "path_len_m")?,
        });
    }
    Ok(out)
}
