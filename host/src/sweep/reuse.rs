//! `--reuse POINTS.csv`: runs that an earlier sweep or report summarised, taken from its
//! `points.csv` instead of being evaluated again.
//!
//! A committed report keeps its `points.csv` but not its per-scenario runs (they can be
//! remade). A row's `run` column names the run file, and the file name ends in the key of
//! what decides the result (resolved configuration, planner, robot, environment, scenarios,
//! model; [`super::run_points`]), so a job whose run file is absent but whose run is named in
//! a reused `points.csv` has that row's statistics. Only the statistics travel: the reused
//! rows print from `points.csv`'s rounding (rates to 2 decimals, distances to 4), so a table
//! that prints a distance to 3 decimals can differ from a fresh run's in that last digit.

use super::{POINTS_HEADER, PointStats};
use anyhow::{Context, Result, bail, ensure};
use std::collections::HashMap;
use std::path::Path;

/// The statistics of every run named in the `points.csv` files `paths`, by run file
/// (relative to the output directory, as the `run` column has it). A run named twice must
/// have the same statistics both times.
///
/// # Errors
/// A file that cannot be read, a header other than [`POINTS_HEADER`], a field that does not
/// parse (file, line and column named), or one run with two different rows.
pub fn read_points(paths: &[impl AsRef<Path>]) -> Result<HashMap<String, PointStats>> {
    let mut out: HashMap<String, PointStats> = HashMap::new();
    for path in paths {
        let path = path.as_ref();
        let mut rd = ::csv::Reader::from_path(path).with_context(|| format!("cannot open {}", path.display()))?;
        let header = rd.headers().with_context(|| format!("{}: no header", path.display()))?;
        ensure!(
            header.iter().collect::<Vec<_>>().join(",") == POINTS_HEADER,
            "{}:1: not a sweep's or report's points.csv (header differs)",
            path.display()
        );
        for (i, rec) in rd.records().enumerate() {
            let line = i + 2;
            let rec = rec.with_context(|| format!("{}:{line}: unreadable row", path.display()))?;
            let (run, stats) = row_stats(&rec).with_context(|| format!("{}:{line}", path.display()))?;
            match out.get(&run) {
                Some(s) if *s != stats => {
                    bail!("{}:{line}: run {run} has two different rows in the reused files", path.display())
                }
                _ => {
                    out.insert(run, stats);
                }
            }
        }
    }
    Ok(out)
}

/// One row's run and statistics.
fn row_stats(rec: &::csv::StringRecord) -> Result<(String, PointStats)> {
    let col = |name: &str| -> Result<&str> {
        let i = POINTS_HEADER.split(',').position(|c| c == name).context("internal: unknown column")?;
        rec.get(i).with_context(|| format!("column {name} missing"))
    };
    let num = |name: &str| -> Result<f64> {
        let v = col(name)?;
        v.parse::<f64>()
            .ok()
            .filter(|x| !x.is_nan() || name == "min_dist_mean_m")
            .with_context(|| format!("{name} = {v:?} is not a number"))
    };
    let count = |name: &str| -> Result<usize> {
        let v = col(name)?;
        v.parse::<usize>().with_context(|| format!("{name} = {v:?} is not a count"))
    };
    let run = col("run")?;
    ensure!(run.starts_with("runs/") && run.ends_with(".csv"), "run = {run:?} is not a run file");
    let (n, collisions) = (count("scenarios")?, count("collisions")?);
    ensure!(n >= 1 && collisions <= n, "collisions {collisions} of {n} scenarios");
    let stats = PointStats {
        n,
        collisions,
        collision_pct: (num("collision_pct")?, num("collision_lo_pct")?, num("collision_hi_pct")?),
        reach_m: (num("reach_mean_m")?, num("reach_median_m")?),
        reach_ci95_m: (num("reach_lo_m")?, num("reach_hi_m")?),
        reach_over_pct: (num("reach_over_0_5_pct")?, num("reach_over_2_pct")?),
        min_dist_path_m: (num("min_dist_mean_m")?, num("path_len_mean_m")?),
    };
    Ok((run.to_owned(), stats))
}
