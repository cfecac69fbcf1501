//! EWAP `obsmat.txt` (BIWI ETH `seq_eth`, `seq_hotel`; OpenTraj's UCY `ewap_format`).
//!
//! One row per agent and annotated frame, 8 columns
//! `frame ped_id pos_x pos_z pos_y v_x v_z v_y`: positions in metres, velocities in m/s, in
//! the dataset's world frame (the ground plane is (pos_x, pos_y); pos_z and v_z are 0). Only
//! frame, id, pos_x and pos_y are used; velocities are recomputed from positions later.
//!
//! **Timing.** Frame numbers are video frames, and the annotation rate differs per sequence:
//! `seq_eth` is annotated every 6 frames and one row is **0.4 s** (the authors' info.txt,
//! their velocity column and the walking speeds agree), so one frame is 0.4/6 s;
//! `seq_hotel` and the UCY obsmat files step 10 frames at 25 fps = 0.4 s, so one frame is
//! 0.04 s. Use [`ETH_SECONDS_PER_FRAME`], [`HOTEL_SECONDS_PER_FRAME`] or
//! [`UCY_SECONDS_PER_FRAME`].

use super::{AgentLabel, Track, group_tracks, text};
use anyhow::Result;
use std::path::Path;

/// `seq_eth`: frames step 6 per 0.4 s row, so 1/15 s per frame.
pub const ETH_SECONDS_PER_FRAME: f64 = 0.4 / 6.0;
/// `seq_hotel` and the UCY `ewap_format` obsmat files: 25 fps, 0.04 s per frame.
pub const HOTEL_SECONDS_PER_FRAME: f64 = 0.04;
/// UCY `ewap_format/*/obsmat.txt`: 25 fps, 0.04 s per frame (10 frames = 0.4 s per row).
pub const UCY_SECONDS_PER_FRAME: f64 = 0.04;

/// Loads an `obsmat.txt`; `t = frame · seconds_per_frame` (s), positions `(pos_x, pos_y)` (m).
/// All agents are [`AgentLabel::Pedestrian`].
pub fn load_obsmat(path: &Path, seconds_per_frame: f64) -> Result<Vec<Track>> {
    parse_obsmat(path, &text::read(path)?, seconds_per_frame)
}

/// [`load_obsmat`] on text already read; `path` names the file in errors.
pub fn parse_obsmat(path: &Path, s: &str, seconds_per_frame: f64) -> Result<Vec<Track>> {
    let mut rows = Vec::new();
    for (ln, line) in text::lines(s) {
        let t = text::tokens(path, ln, line, 8, false)?;
        let frame = text::int(path, ln, 1, t[0])?;
        let id = text::int(path, ln, 2, t[1])?;
        let x = text::num(path, ln, 3, t[2])?;
        for (c, tok) in t.iter().enumerate().skip(3) {
            text::num(path, ln, c + 1, tok)?;
        }
        let y = text::num(path, ln, 5, t[4])?;
        rows.push((ln, id, AgentLabel::Pedestrian, frame as f64 * seconds_per_frame, [x, y]));
    }
    group_tracks(path, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_crlf_tabs_and_no_final_newline() {
        let body = "   7.8000000e+02   1.0000000e+00   8.4568443e+00   0.0000000e+00   3.5880664e+00   1.67 0 0.17\r\n\
                    786\t1\t9.0\t0\t3.5\t1.6\t0\t0.3\r\n\
                    780 2  1.0 0 2.0 0 0 0";
        let p = text::temp_file("ewap_ok", "obsmat.txt", body.as_bytes());
        let tr = load_obsmat(&p, ETH_SECONDS_PER_FRAME).unwrap();
        assert_eq!(tr.len(), 2);
        assert_eq!(tr[0].id, 1);
        assert_eq!(tr[0].samples.len(), 2);
        assert!((tr[0].samples[0].0 - 52.0).abs() < 1e-9, "780 frames · 1/15 s");
        assert!((tr[0].samples[1].0 - tr[0].samples[0].0 - 0.4).abs() < 1e-9, "one row = 0.4 s");
        assert_eq!(tr[0].samples[0].1, [8.4568443, 3.5880664]);
        assert_eq!(tr[1].samples, vec![(52.0, [1.0, 2.0])]);
    }

    #[test]
    fn malformed_line_names_file_and_line() {
        let p = text::temp_file("ewap_bad", "obsmat.txt", b"780 1 1 0 2 0 0 0\r\n786 1 1.1 0 x 0 0 0\r\n");
        let e = format!("{:#}", load_obsmat(&p, 0.04).unwrap_err());
        assert!(e.contains("obsmat.txt:2:") && e.contains("column 5"), "{e}");
        let p = text::temp_file("ewap_short", "obsmat.txt", b"780 1 1 0 2 0 0 0\n\n786 1 1.1 0\n");
        let e = format!("{:#}", load_obsmat(&p, 0.04).unwrap_err());
        assert!(e.contains("obsmat.txt:3:") && e.contains("expected 8 columns"), "{e}");
        let p = text::temp_file("ewap_dup", "obsmat.txt", b"780 1 1 0 2 0 0 0\n780 1 1.5 0 2 0 0 0\n");
        let e = format!("{:#}", load_obsmat(&p, 0.04).unwrap_err());
        assert!(e.contains("obsmat.txt:2:") && e.contains("second row"), "{e}");
    }
}
