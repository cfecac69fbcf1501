//! `flowmppi data …` subcommands: dataset statistics, training windows, replay suites.

use super::{LoadCounts, ewap, sdd, sgan, suite, trajnet, vsp, windows};
use anyhow::{Context, Result, bail, ensure};
use clap::{Args, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};

/// Dataset subcommands.
#[derive(Subcommand, Debug)]
pub enum DataCommand {
    /// Rows and tracks per file and label for every loader.
    Stats(StatsArgs),
    /// Agent-centric 10 Hz training windows from ETH eth + hotel obsmat.txt.
    BuildTrain(BuildTrainArgs),
    /// A replay suite (300 scenarios) for UCY, SDD or one Social-GAN file.
    BuildSuite(BuildSuiteArgs),
    /// Counts of a suite file.
    SuiteInfo(SuiteInfoArgs),
}

/// `data stats`.
#[derive(Args, Debug)]
pub struct StatsArgs {
    /// Data directory (default ../shared/data).
    #[arg(long)]
    pub data: Option<PathBuf>,
}

/// `data build-train`.
#[derive(Args, Debug)]
pub struct BuildTrainArgs {
    /// Data directory (default ../shared/data).
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Output training-window file.
    #[arg(long)]
    pub out: PathBuf,
    /// Steps (0.1 s) between window starts.
    #[arg(long, default_value_t = 1)]
    pub stride: usize,
    /// Shortest window kept, steps.
    #[arg(long, default_value_t = 10)]
    pub min_len: usize,
}

/// Which suite to build.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SuiteEnv {
    /// zara01, zara02, students001, students003 (Social-GAN files).
    Ucy,
    /// Stanford Drone raw annotations (with bicyclists).
    Sdd,
    /// One Social-GAN format file given by --data.
    Replay,
}

/// `data build-suite`.
#[derive(Args, Debug)]
pub struct BuildSuiteArgs {
    /// Which suite.
    #[arg(long, value_enum)]
    pub env: SuiteEnv,
    /// Data directory (default ../shared/data): laid out like `shared/data`, or for `--env sdd`
    /// also like `shared/data/sdd` (`annotations/` and `estimated_scales.yaml`); for
    /// `--env replay`, the Social-GAN file.
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Output suite file.
    #[arg(long)]
    pub out: PathBuf,
    /// Number of scenarios.
    #[arg(long, default_value_t = suite::SUITE_SIZE)]
    pub n: usize,
    /// Also drop candidates in which another agent comes closer than this (metres) to the
    /// recorded agent the robot replaces; 0.5 keeps only scenes that the pedestrian itself got
    /// through without a collision. 0 (the default) is the committed rule.
    #[arg(long, default_value_t = 0.0)]
    pub min_path_clearance: f64,
    /// Also drop candidates in which another agent enters the view (its first tracked instant
    /// after the start) closer than this (metres) to the recorded agent's path: it could
    /// appear inside the robot, unseen. 1 is the start clearance's distance. 0 (the default)
    /// is the committed rule.
    #[arg(long, default_value_t = 0.0)]
    pub min_entry_clearance: f64,
    /// Take the candidates a fraction F of the way into each stride (`⌊(i + F)·C/n⌋`); 0.5
    /// gives a suite disjoint from the default one (when there are at least 2n candidates),
    /// for tuning on scenes that the reported suite does not hold. 0 (the default) is the
    /// committed rule.
    #[arg(long, default_value_t = 0.0)]
    pub pick_offset: f64,
    /// Drop candidates whose goal is farther than this from the start (metres): out of reach
    /// at the robot's 2 m/s in 8 s. 0 turns it off (the suites committed before 2026-12-16).
    #[arg(long, default_value_t = 16.0)]
    pub max_goal_distance: f64,
    /// Drop candidates whose recorded agent moves faster than this (m/s, over any 1 s of the
    /// window): mislabelled cyclists. 0 turns it off (the suites committed before 2026-12-16).
    #[arg(long, default_value_t = 2.5)]
    pub max_agent_speed: f64,
}

/// `data suite-info`.
#[derive(Args, Debug)]
pub struct SuiteInfoArgs {
    /// Suite file.
    pub suite: PathBuf,
}

/// The data directory: `--data`, else [`crate::default_data_dir`].
pub fn resolve_data_dir(data: Option<PathBuf>) -> Result<PathBuf> {
    match data.or_else(crate::default_data_dir) {
        Some(d) if d.is_dir() => Ok(d),
        Some(d) => bail!("data directory {} does not exist", d.display()),
        None => bail!("no --data given and ../shared/data does not exist"),
    }
}

/// Runs a `data` subcommand.
pub fn run(c: DataCommand) -> Result<()> {
    match c {
        DataCommand::Stats(a) => stats(&resolve_data_dir(a.data)?),
        DataCommand::BuildTrain(a) => {
            crate::output::check_writable(&a.out)?;
            let dir = resolve_data_dir(a.data)?;
            let rule = windows::WindowRule { stride: a.stride, min_len: a.min_len, ..Default::default() };
            let (ws, report) = windows::eth_training_windows(&dir, &rule)?;
            println!(
                "rule: 10 Hz, window starts every {} step(s), length min(80, rest) >= {} steps, heading by first 0.1 m",
                rule.stride, rule.min_len
            );
            for r in &report {
                println!(
                    "{}: {} rows, {} tracks, {} gap-free pieces, {} positions at 10 Hz, median speed {:.3} m/s -> {} windows ({} of 80 steps)",
                    r.name, r.rows, r.tracks, r.pieces, r.positions, r.median_speed, r.windows, r.full_windows
                );
            }
            windows::write_windows(&a.out, &ws)?;
            let full = ws.iter().filter(|w| w.vel.len() == 80).count();
            println!("total: {} windows ({full} of 80 steps) -> {}", ws.len(), a.out.display());
            Ok(())
        }
        DataCommand::BuildSuite(a) => {
            crate::output::check_writable(&a.out)?;
            ensure!(
                a.min_path_clearance.is_finite() && a.min_path_clearance >= 0.0,
                "--min-path-clearance must be a finite distance >= 0 (metres), not {}",
                a.min_path_clearance
            );
            ensure!(
                a.pick_offset.is_finite() && (0.0..1.0).contains(&a.pick_offset),
                "--pick-offset must lie in [0, 1), not {}",
                a.pick_offset
            );
            for (name, v) in [
                ("--max-goal-distance", a.max_goal_distance),
                ("--max-agent-speed", a.max_agent_speed),
                ("--min-entry-clearance", a.min_entry_clearance),
            ] {
                ensure!(v.is_finite() && v >= 0.0, "{name} must be a finite value >= 0 (0 turns it off), not {v}");
            }
            let rule = suite::SuiteRule {
                min_path_clearance: a.min_path_clearance,
                pick_offset: a.pick_offset,
                max_goal_distance: a.max_goal_distance,
                max_agent_speed: a.max_agent_speed,
                min_entry_clearance: a.min_entry_clearance,
                ..Default::default()
            };
            let s = match a.env {
                SuiteEnv::Ucy => suite::build_ucy_suite(&resolve_data_dir(a.data)?, a.n, &rule)?,
                SuiteEnv::Sdd => suite::build_sdd_suite(&resolve_data_dir(a.data)?, a.n, &rule)?,
                SuiteEnv::Replay => {
                    let Some(f) = a.data else { bail!("--env replay needs --data FILE (a Social-GAN file)") };
                    suite::build_suite_from_sgan_file(&f, a.n, &rule)?
                }
            };
            s.write(&a.out)?;
            println!("{}: {} -> {}", s.name, s.counts(), a.out.display());
            println!("selection: {}", s.selection);
            Ok(())
        }
        DataCommand::SuiteInfo(a) => {
            let s = suite::read_suite(&a.suite)?;
            println!("{}: {}", s.name, s.counts());
            println!("rule: {}", s.rule);
            println!("selection: {}", s.selection);
            Ok(())
        }
    }
}

fn show(dir: &Path, file: &Path, c: &LoadCounts) {
    println!("{}: {c}", file.strip_prefix(dir).unwrap_or(file).display());
}

fn stats(dir: &Path) -> Result<()> {
    for (seq, spf) in [("eth", ewap::ETH_SECONDS_PER_FRAME), ("hotel", ewap::HOTEL_SECONDS_PER_FRAME)] {
        let f = dir.join(format!("eth/ewap/seq_{seq}/obsmat.txt"));
        show(dir, &f, &LoadCounts::of(&ewap::load_obsmat(&f, spf)?));
    }
    for scene in ["zara01", "zara02", "students03"] {
        let f = dir.join(format!("ucy/ewap_format/{scene}/obsmat.txt"));
        show(dir, &f, &LoadCounts::of(&ewap::load_obsmat(&f, ewap::UCY_SECONDS_PER_FRAME)?));
    }
    for sub in ["eth/sgan/all_data", "ucy/sgan/all_data"] {
        let mut files = list(&dir.join(sub), "txt")?;
        files.sort();
        for f in files {
            show(dir, &f, &LoadCounts::of(&sgan::load_sgan(&f, sgan::seconds_per_frame_for(&f))?));
        }
    }
    for scene in ["zara01", "zara02", "students01", "students03", "uni_examples"] {
        let f = dir.join(format!("ucy/crowds_raw/{scene}/annotation.vsp"));
        show(dir, &f, &LoadCounts::of(&vsp::load_vsp(&f, &vsp::UCY_SGAN_H)?));
    }
    let scales = sdd::read_scales(&dir.join("sdd/estimated_scales.yaml"))?;
    println!("sdd/estimated_scales.yaml: {} videos", scales.len());
    let mut total = LoadCounts::default();
    let (mut rows, mut lost) = (0, 0);
    for (name, file, scale) in sdd_all(dir, &scales)? {
        let (tr, st) = sdd::load_annotations_counted(&file, scale.metres_per_pixel)?;
        let c = LoadCounts::of(&tr);
        println!(
            "sdd {name} (scale {} m/px, certainty {}): {} rows read, {} lost dropped, {c}",
            scale.metres_per_pixel, scale.certainty, st.rows, st.lost
        );
        for (l, n) in &c.rows {
            *total.rows.entry(*l).or_default() += n;
        }
        for (l, n) in &c.tracks {
            *total.tracks.entry(*l).or_default() += n;
        }
        rows += st.rows;
        lost += st.lost;
    }
    println!("sdd raw total: {rows} rows read, {lost} lost dropped, {total}");
    for split in ["train", "test"] {
        let mut files = list(&dir.join("sdd/trajnet_split_meters").join(split), "txt")?;
        files.sort();
        let (mut r, mut t) = (0, 0);
        for f in &files {
            let c = LoadCounts::of(&trajnet::load_trajnet(f)?);
            r += c.total_rows();
            t += c.total_tracks();
        }
        println!("sdd trajnet {split}: {} files, {r} rows, {t} chunks", files.len());
    }
    Ok(())
}

/// Every raw SDD video with a scale (including the certainty-0 guesses), in path order.
fn sdd_all(
    dir: &Path,
    scales: &std::collections::BTreeMap<(String, String), sdd::Scale>,
) -> Result<Vec<(String, PathBuf, sdd::Scale)>> {
    let mut out = Vec::new();
    for ((scene, video), scale) in scales {
        let f = dir.join("sdd/annotations").join(scene).join(video).join("annotations.txt");
        if f.is_file() {
            out.push((format!("{scene}/{video}"), f, *scale));
        }
    }
    Ok(out)
}

fn list(dir: &Path, ext: &str) -> Result<Vec<PathBuf>> {
    Ok(std::fs::read_dir(dir)
        .with_context(|| format!("listing {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect())
}
