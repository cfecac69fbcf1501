//! The training-window file: agent-centric velocity sequences that the CFM trainer reads.
//!
//! Format (little-endian): magic `b"FMWIN\0\0\x01"` (8 bytes), `u32` window count, then per
//! window a `u16` length L (1..=80) and L pairs of `f32` (v_x, v_y) in m/s at dt = 0.1 s, in
//! the agent-centric frame (origin at the first position, initial heading on +x). The goal of
//! a window is its end point `Σ u·dt`.
//!
//! # How windows are cut ([`WindowRule`], [`windows_from_piece`])
//!
//! Source: ETH `seq_eth` and `seq_hotel` `obsmat.txt` with 0.4 s per row
//! ([`eth_training_windows`]), resampled to the absolute 10 Hz grid by linear interpolation,
//! splitting a track at any gap over [`super::resample::MAX_GAP`] (1 s). On each gap-free
//! piece of N positions (N − 1 velocities) a window starts at every `stride`-th grid step
//! `s = 0, stride, 2·stride, …` (default every 0.1 s step) and takes the next
//! `L = min(80, N − 1 − s)` velocities `u_t = (p_{t+1} − p_t)/dt`; it is kept when
//! `L ≥ min_len` (default 10). So every window is 80 steps long except the last ones of each
//! piece, which shrink to 10; a trainer drawing `L` uses the windows with at least `L` steps.
//! Agent-centric frame: origin at `p_s`; the initial heading is the direction from `p_s` to
//! the first later position of the window at least [`WindowRule::heading_min_dist`]
//! (0.1 m) away, rotated onto +x; a window in which the agent never moves that far keeps the
//! world orientation (heading 0).

use super::{ewap, resample};
use anyhow::{Context, Result, bail, ensure};
use std::io::Read;
use std::path::Path;

/// File magic of the training-window format, version 1.
pub const MAGIC: [u8; 8] = *b"FMWIN\0\0\x01";

/// One agent-centric velocity sequence, m/s at 10 Hz.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainingWindow {
    /// Velocities (v_x, v_y), m/s; at most 80.
    pub vel: Vec<[f32; 2]>,
}

impl TrainingWindow {
    /// The end point `Σ u·dt` (the goal the model is conditioned on), metres.
    pub fn end_point(&self) -> [f32; 2] {
        let mut p = [0.0f32; 2];
        for v in &self.vel {
            p[0] += v[0] * flowmppi_core::DT;
            p[1] += v[1] * flowmppi_core::DT;
        }
        p
    }
}

/// Writes windows to `path` atomically (a temporary file renamed into place).
pub fn write_windows(path: &Path, windows: &[TrainingWindow]) -> Result<()> {
    crate::output::write_atomic_with(path, |f| {
        f.write_all(&MAGIC)?;
        f.write_all(&u32::try_from(windows.len())?.to_le_bytes())?;
        for w in windows {
            ensure!(!w.vel.is_empty() && w.vel.len() <= 80, "window length {} outside 1..=80", w.vel.len());
            f.write_all(&(w.vel.len() as u16).to_le_bytes())?;
            for v in &w.vel {
                f.write_all(&v[0].to_le_bytes())?;
                f.write_all(&v[1].to_le_bytes())?;
            }
        }
        Ok(())
    })
}

/// Reads a training-window file written by [`write_windows`].
pub fn read_windows(path: &Path) -> Result<Vec<TrainingWindow>> {
    let mut bytes = Vec::new();
    std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?.read_to_end(&mut bytes)?;
    parse_windows(&bytes).with_context(|| format!("reading training windows from {}", path.display()))
}

/// Parses the bytes of a training-window file.
pub fn parse_windows(bytes: &[u8]) -> Result<Vec<TrainingWindow>> {
    ensure!(bytes.len() >= 12 && bytes[..8] == MAGIC, "not a training-window file (bad magic)");
    let n = u32::from_le_bytes(bytes[8..12].try_into()?) as usize;
    let mut at = 12;
    let mut out = Vec::with_capacity(n.min(1 << 20));
    for i in 0..n {
        let Some(l) = bytes.get(at..at + 2) else { bail!("truncated at window {i}") };
        let l = u16::from_le_bytes([l[0], l[1]]) as usize;
        ensure!((1..=80).contains(&l), "window {i} has length {l}, outside 1..=80");
        at += 2;
        let Some(body) = bytes.get(at..at + 8 * l) else { bail!("truncated in window {i}") };
        let vel = body
            .chunks_exact(8)
            .map(|c| [f32::from_le_bytes([c[0], c[1], c[2], c[3]]), f32::from_le_bytes([c[4], c[5], c[6], c[7]])])
            .collect();
        at += 8 * l;
        out.push(TrainingWindow { vel });
    }
    ensure!(at == bytes.len(), "{} trailing bytes after {n} windows", bytes.len() - at);
    Ok(out)
}

/// How [`windows_from_piece`] cuts a 10 Hz piece into training windows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowRule {
    /// Longest window, steps (80 = 8 s).
    pub max_len: usize,
    /// Shortest window kept, steps.
    pub min_len: usize,
    /// Steps between two window starts (1 = every 0.1 s).
    pub stride: usize,
    /// Distance the agent must have moved from the window's first position for the direction
    /// to define the initial heading, metres.
    pub heading_min_dist: f64,
}

impl Default for WindowRule {
    fn default() -> Self {
        Self { max_len: 80, min_len: 10, stride: 1, heading_min_dist: 0.1 }
    }
}

/// The initial heading (rad) of the positions `pos`: direction from `pos[0]` to the first
/// later position at least `min_dist` metres away; `None` when the agent never moves that far.
pub fn initial_heading(pos: &[[f64; 2]], min_dist: f64) -> Option<f64> {
    let p0 = *pos.first()?;
    pos.iter().skip(1).find_map(|p| {
        let d = [p[0] - p0[0], p[1] - p0[1]];
        (d[0].hypot(d[1]) >= min_dist).then(|| d[1].atan2(d[0]))
    })
}

/// Cuts one 10 Hz piece (positions in metres, `dt` = 0.1 s apart) into agent-centric windows
/// by `rule` (see the module docs).
pub fn windows_from_piece(pos: &[[f64; 2]], rule: &WindowRule) -> Vec<TrainingWindow> {
    let dt = resample::DT;
    let n_vel = pos.len().saturating_sub(1);
    let mut out = Vec::new();
    let mut s = 0;
    let stride = rule.stride.max(1);
    let max_len = rule.max_len.clamp(1, 80);
    while s < n_vel && n_vel - s >= rule.min_len.max(1) {
        let l = max_len.min(n_vel - s);
        let seg = &pos[s..=s + l];
        let th = initial_heading(seg, rule.heading_min_dist).unwrap_or(0.0);
        let (c, sn) = (th.cos(), th.sin());
        let vel = seg
            .windows(2)
            .map(|w| {
                let u = [(w[1][0] - w[0][0]) / dt, (w[1][1] - w[0][1]) / dt];
                [(c * u[0] + sn * u[1]) as f32, (-sn * u[0] + c * u[1]) as f32]
            })
            .collect();
        out.push(TrainingWindow { vel });
        s += stride;
    }
    out
}

/// What [`eth_training_windows`] built from one sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowSource {
    /// Sequence name (`"eth"`, `"hotel"`).
    pub name: String,
    /// Rows of its obsmat.txt.
    pub rows: usize,
    /// Agents (tracks).
    pub tracks: usize,
    /// Gap-free 10 Hz pieces.
    pub pieces: usize,
    /// 10 Hz positions over all pieces.
    pub positions: usize,
    /// Windows cut.
    pub windows: usize,
    /// Of which full length (`rule.max_len` steps).
    pub full_windows: usize,
    /// Median walking speed over all 10 Hz steps, m/s.
    pub median_speed: f64,
}

/// Builds the training windows from `data_dir/eth/ewap/seq_{eth,hotel}/obsmat.txt` (0.4 s per
/// row for both) by `rule`; returns them (eth first, then hotel, tracks in id order, windows
/// in start order) and a summary per sequence.
pub fn eth_training_windows(data_dir: &Path, rule: &WindowRule) -> Result<(Vec<TrainingWindow>, Vec<WindowSource>)> {
    let mut all = Vec::new();
    let mut report = Vec::new();
    for (name, spf) in [("eth", ewap::ETH_SECONDS_PER_FRAME), ("hotel", ewap::HOTEL_SECONDS_PER_FRAME)] {
        let path = data_dir.join(format!("eth/ewap/seq_{name}/obsmat.txt"));
        let tracks = ewap::load_obsmat(&path, spf)?;
        let pieces = resample::resample_all(&tracks, resample::DT, resample::MAX_GAP);
        let mut speeds = Vec::new();
        let before = all.len();
        for p in &pieces {
            speeds.extend(p.pos.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) / resample::DT));
            all.extend(windows_from_piece(&p.pos, rule));
        }
        speeds.sort_by(f64::total_cmp);
        let new = &all[before..];
        report.push(WindowSource {
            name: name.to_string(),
            rows: tracks.iter().map(|t| t.samples.len()).sum(),
            tracks: tracks.len(),
            pieces: pieces.len(),
            positions: pieces.iter().map(|p| p.pos.len()).sum(),
            windows: new.len(),
            full_windows: new.iter().filter(|w| w.vel.len() == rule.max_len).count(),
            median_speed: speeds.get(speeds.len() / 2).copied().unwrap_or(f64::NAN),
        });
    }
    Ok((all, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agent_centric_windows() {
        // Walking at 1.2 m/s along +y (heading π/2), 30 positions = 29 velocities.
        let pos: Vec<[f64; 2]> = (0..30).map(|i| [3.0, 1.0 + 0.12 * i as f64]).collect();
        let rule = WindowRule { max_len: 20, min_len: 10, stride: 5, heading_min_dist: 0.1 };
        let ws = windows_from_piece(&pos, &rule);
        // Starts 0, 5, 10, 15 (lengths 20, 20, 19, 14); start 20 has 9 < 10 steps left.
        assert_eq!(ws.iter().map(|w| w.vel.len()).collect::<Vec<_>>(), vec![20, 20, 19, 14]);
        for w in &ws {
            for v in &w.vel {
                assert!((v[0] - 1.2).abs() < 1e-5 && v[1].abs() < 1e-5, "{v:?}");
            }
        }
        let e = ws[0].end_point();
        assert!((e[0] - 2.4).abs() < 1e-4 && e[1].abs() < 1e-5);
        // Standing still: heading falls back to 0, velocities stay 0.
        assert!(initial_heading(&[[1.0, 1.0], [1.05, 1.0]], 0.1).is_none());
    }

    #[test]
    fn round_trip_and_corruption() {
        let ws =
            vec![TrainingWindow { vel: vec![[1.0, 0.0]; 80] }, TrainingWindow { vel: vec![[0.5, -0.25], [0.1, 0.2]] }];
        let dir = crate::scratch::ScratchDir::new("windows").unwrap();
        let p = dir.join("w.bin");
        write_windows(&p, &ws).unwrap();
        assert_eq!(read_windows(&p).unwrap(), ws);
        let bytes = std::fs::read(&p).unwrap();
        assert!(parse_windows(&bytes[..bytes.len() - 1]).is_err());
        let mut bad = bytes.clone();
        bad[0] = b'X';
        assert!(parse_windows(&bad).is_err());
    }
}
