//! `flowmppi train`, `flowmppi export`, `flowmppi model-check`.

use super::config::Config;
use super::trainer::{self, RunOptions};
use crate::data::windows::{TrainingWindow, read_windows};
use anyhow::Result;
use std::path::{Path, PathBuf};

/// Arguments of `flowmppi train`.
#[derive(clap::Args, Debug)]
pub struct TrainArgs {
    /// Model config (`models/<name>.toml`).
    #[arg(long)]
    pub config: PathBuf,
    /// Training-window file (`flowmppi data build-train`); without it, synthetic curved walks.
    #[arg(long)]
    pub windows: Option<PathBuf>,
    /// Run directory for checkpoints (default `runs/<name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue from the checkpoint in the run directory.
    #[arg(long)]
    pub resume: bool,
    /// Stop after this many steps in this session.
    #[arg(long)]
    pub max_steps: Option<u64>,
    /// Stop (with a checkpoint) after this many minutes.
    #[arg(long)]
    pub max_minutes: Option<f64>,
    /// Print one line per validation instead of a progress bar (for logs).
    #[arg(long)]
    pub no_progress: bool,
}

/// Arguments of `flowmppi export`.
#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    /// Checkpoint weights (`runs/<name>/model.safetensors`) or the run directory.
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// The config the checkpoint was trained with.
    #[arg(long)]
    pub config: PathBuf,
    /// Output blob (`models/<name>.fmb`).
    #[arg(long)]
    pub out: PathBuf,
    /// `int8` (per-channel scales), `f32`, or `both` (`<out>` int8 and `<stem>.f32.fmb` f32).
    #[arg(long, default_value = "both")]
    pub precision: String,
}

/// Arguments of `flowmppi model-check`.
#[derive(clap::Args, Debug)]
pub struct ModelCheckArgs {
    /// Model blob(s) to check (f32 or int8); repeat to compare.
    #[arg(long, required = true)]
    pub model: Vec<PathBuf>,
    /// Training-window file; the held-out (validation) windows are used. Without it, synthetic.
    #[arg(long)]
    pub windows: Option<PathBuf>,
    /// Held-out windows to condition on (at most).
    #[arg(long, default_value_t = 200)]
    pub max_windows: usize,
    /// Samples per window (best-of-N ADE uses all; the other figures average over all).
    #[arg(long, default_value_t = 8)]
    pub samples: usize,
    /// Sequence lengths to check (the first L steps of windows at least L long).
    #[arg(long, value_delimiter = ',', default_value = "80,40")]
    pub lens: Vec<usize>,
    /// Noise seed.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
}

/// Loads `--windows` or falls back to synthetic windows.
pub fn load_windows(path: Option<&Path>) -> Result<Vec<TrainingWindow>> {
    match path {
        Some(p) => read_windows(p),
        None => {
            eprintln!("no --windows given: using 20000 synthetic curved walks");
            Ok(super::synth::synthetic_windows(20_000, 11))
        }
    }
}

/// Runs `flowmppi train`.
pub fn train(a: TrainArgs) -> Result<()> {
    let cfg = Config::load(&a.config)?;
    let windows = load_windows(a.windows.as_deref())?;
    let dir = a.out.clone().unwrap_or_else(|| PathBuf::from("runs").join(&cfg.name));
    crate::output::check_dir_writable(&dir)?;
    eprintln!(
        "training {} ({}) on {} windows, {} candle threads{}, run dir {}",
        cfg.name,
        cfg.arch,
        windows.len(),
        candle_core::utils::get_num_threads(),
        if candle_core::utils::get_num_threads() == 1 { "" } else { " (set RAYON_NUM_THREADS=1 for fixed bits)" },
        dir.display()
    );
    let st = trainer::run(
        &cfg,
        &windows,
        &RunOptions {
            dir: dir.clone(),
            resume: a.resume,
            progress: !a.no_progress,
            max_steps: a.max_steps,
            max_minutes: a.max_minutes,
        },
    )?;
    if let Some(h) = st.history.last() {
        println!(
            "{}: step {} train loss {:.5} val loss {:.5}, {:.0} s, checkpoint in {}",
            cfg.name,
            h.0,
            h.1,
            h.2,
            st.seconds,
            dir.display()
        );
    }
    Ok(())
}

/// Runs `flowmppi export`.
pub fn export(a: ExportArgs) -> Result<()> {
    super::export::run(&a)
}

/// Runs `flowmppi model-check`.
pub fn model_check(a: ModelCheckArgs) -> Result<()> {
    super::check::run(&a)
}
