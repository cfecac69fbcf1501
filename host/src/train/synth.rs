//! Synthetic training windows for development and tests: smooth curved walks at 1–1.5 m/s.

use crate::data::windows::{TrainingWindow, read_windows};
use anyhow::Result;
use flowmppi_core::rng::Xoshiro128pp;
use std::path::Path;

/// `n` agent-centric windows (initial heading +x): speed U(1, 1.5) m/s with a slow drift, turn
/// rate `a·sin(b·t + c)` rad/s; one in five is shorter than 80 steps (20..80).
pub fn synthetic_windows(n: usize, seed: u64) -> Vec<TrainingWindow> {
    let mut u = Xoshiro128pp::from_u64(seed);
    (0..n)
        .map(|_| {
            let len = if u.uniform(0.0, 1.0) < 0.2 { 20 + (u.next_word() as usize) % 60 } else { 80 };
            let speed = u.uniform(1.0, 1.5);
            let drift = u.uniform(-0.2, 0.2);
            let (a, b, c) = (u.uniform(-0.6, 0.6), u.uniform(0.1, 0.8), u.uniform(0.0, std::f32::consts::TAU));
            let mut th = 0.0f32;
            let mut vel = Vec::with_capacity(len);
            for t in 0..len {
                let tt = t as f32 * 0.1;
                let s = speed + drift * tt / 8.0;
                vel.push([s * th.cos(), s * th.sin()]);
                th += 0.1 * a * (b * tt + c).sin();
            }
            TrainingWindow { vel }
        })
        .collect()
}

/// Loads `--windows` or falls back to synthetic windows.
pub fn windows_or_synthetic(path: Option<&Path>) -> Result<Vec<TrainingWindow>> {
    match path {
        Some(p) => read_windows(p),
        None => {
            eprintln!("no --windows given: using 20000 synthetic curved walks");
            Ok(synthetic_windows(20_000, 11))
        }
    }
}
