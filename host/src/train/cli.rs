//! `flowmppi train`, `flowmppi export`, `flowmppi model-check`.

use super::config::Config;
use super::trainer::{self, RunOptions};
use anyhow::Result;
use std::path::PathBuf;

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

/// Runs `flowmppi train`.
pub fn train(a: TrainArgs) -> Result<()> {
    let cfg = Config::load(&a.config)?;
    let windows = super::synth::windows_or_synthetic(a.windows.as_deref())?;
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
    if let Some(e) = st.ema_history.last() {
        println!(
            "{}: moving average (train.ema_decay {}) val loss {:.5} at step {}, in {}",
            cfg.name,
            cfg.train.ema_decay,
            e.1,
            e.0,
            dir.join(super::ema::EMA_FILE).display()
        );
    }
    Ok(())
}
