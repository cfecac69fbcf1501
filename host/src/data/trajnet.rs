//! The TrajNet SDD split in metres (SocialVAE `data/sdd/{train,test}/<scene>_<k>.txt`).
//!
//! Space-separated `frame seg_id x y`: x, y in **metres** (pixel box centre × the video's
//! estimated scale, image axes, y down), frame step 12 = **0.4 s** ([`SECONDS_PER_FRAME`]).
//! Each `seg_id` is exactly one 20-step (8 s) chunk, not a full track, so a [`Track`] here is
//! one chunk. There is no label column: the split is pedestrian-only by definition (99 % of
//! the chunks that match a raw file are Pedestrian), and the tracks are labelled
//! [`AgentLabel::Unknown`] rather than claimed as pedestrians.

use super::{AgentLabel, Track, group_tracks, text};
use anyhow::Result;
use std::path::Path;

/// Seconds per frame: 12 frames = 0.4 s.
pub const SECONDS_PER_FRAME: f64 = 0.4 / 12.0;

/// Loads a TrajNet split file; `t = frame · 0.4/12` s, positions in metres.
pub fn load_trajnet(path: &Path) -> Result<Vec<Track>> {
    parse_trajnet(path, &text::read(path)?)
}

/// [`load_trajnet`] on text already read; `path` names the file in errors.
pub fn parse_trajnet(path: &Path, s: &str) -> Result<Vec<Track>> {
    let mut rows = Vec::new();
    for (ln, line) in text::lines(s) {
        let t = text::tokens(path, ln, line, 4, false)?;
        let frame = text::int(path, ln, 1, t[0])?;
        let id = text::int(path, ln, 2, t[1])?;
        let x = text::num(path, ln, 3, t[2])?;
        let y = text::num(path, ln, 4, t[3])?;
        rows.push((ln, id, AgentLabel::Unknown, frame as f64 * SECONDS_PER_FRAME, [x, y]));
    }
    group_tracks(path, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_times() {
        let body = "0 32.0 40.030979682 60.1769242985\r\n12 32.0 40.030979682 60.0278331265\r\n24\t32.0  40.0 59.8";
        let p = text::temp_file("trajnet_ok", "gates_2.txt", body.as_bytes());
        let tr = load_trajnet(&p).unwrap();
        assert_eq!(tr.len(), 1);
        assert_eq!(tr[0].id, 32);
        assert_eq!(tr[0].label, AgentLabel::Unknown);
        assert_eq!(tr[0].samples.len(), 3);
        assert!((tr[0].samples[2].0 - 0.8).abs() < 1e-12);
        assert_eq!(tr[0].samples[2].1, [40.0, 59.8]);
    }

    #[test]
    fn malformed_line_names_file_and_line() {
        let p = text::temp_file("trajnet_bad", "gates_2.txt", b"0 32.0 40.0 60.1\r\n12 32.0 40.0\r\n");
        let e = format!("{:#}", load_trajnet(&p).unwrap_err());
        assert!(e.contains("gates_2.txt:2:") && e.contains("expected 4 columns"), "{e}");
    }
}
