//! The training-window file: agent-centric velocity sequences that the CFM trainer reads.
//!
//! Format (little-endian): magic `b"FMWIN\0\0\x01"` (8 bytes), `u32` window count, then per
//! window a `u16` length L (1..=80) and L pairs of `f32` (v_x, v_y) in m/s at dt = 0.1 s, in
//! the agent-centric frame (origin at the first position, initial heading on +x). The goal of
//! a window is its end point `Σ u·dt`.

use anyhow::{Context, Result, bail, ensure};
use std::io::{Read, Write};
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
    let tmp = path.with_extension("tmp");
    {
        let mut f = std::io::BufWriter::new(
            std::fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?,
        );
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
        f.flush()?;
    }
    std::fs::rename(&tmp, path).with_context(|| format!("renaming into {}", path.display()))?;
    Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_corruption() {
        let ws =
            vec![TrainingWindow { vel: vec![[1.0, 0.0]; 80] }, TrainingWindow { vel: vec![[0.5, -0.25], [0.1, 0.2]] }];
        let dir = std::env::temp_dir().join(format!("fmwin-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("w.bin");
        write_windows(&p, &ws).unwrap();
        assert_eq!(read_windows(&p).unwrap(), ws);
        let bytes = std::fs::read(&p).unwrap();
        assert!(parse_windows(&bytes[..bytes.len() - 1]).is_err());
        let mut bad = bytes.clone();
        bad[0] = b'X';
        assert!(parse_windows(&bad).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
