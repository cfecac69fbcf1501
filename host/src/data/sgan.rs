//! Social-GAN benchmark files (`frame ped_id x y`, tab-separated, metres).
//!
//! Used for UCY (`crowds_zara01.txt`, `crowds_zara02.txt`, `students001.txt`,
//! `students003.txt`, `uni_examples.txt`) and for the ETH copies (`biwi_eth.txt`,
//! `biwi_hotel.txt`). The frame step is 10 video frames; for UCY and hotel (25 fps) that is
//! **0.4 s** per row ([`SECONDS_PER_FRAME`] = 0.04 s).
//!
//! **ETH pitfall.** `biwi_eth.txt` keeps the original `seq_eth` frame numbers, on which
//! 6 frames = 0.4 s (the obsmat annotation step), re-interpolated to a step of 10 frames. The literature reads every row as 0.4 s, which makes ETH walkers
//! 10/6 ≈ 1.67× too fast (median 2.45 m/s). The physically right rate for that file is
//! [`ETH_SECONDS_PER_FRAME`] = 1/15 s per frame (0.667 s per row);
//! [`seconds_per_frame_for`] picks it by file name. Train on `ewap/seq_eth/obsmat.txt`.
//!
//! World frame: the file's (x, y) in metres; for UCY it is the centred-pixel frame scaled by
//! the `students03/H.txt` diagonal (see [`super::vsp`]), not OpenTraj's `H.txt` frame.

use super::{AgentLabel, Track, group_tracks, text};
use anyhow::Result;
use std::path::Path;

/// Seconds per frame of the UCY and hotel sgan files: 10 frames = 0.4 s.
pub const SECONDS_PER_FRAME: f64 = 0.04;
/// Physically right seconds per frame of `biwi_eth.txt` (0.4 s = 6 frames).
pub const ETH_SECONDS_PER_FRAME: f64 = 0.4 / 6.0;

/// The physically right seconds per frame for a sgan file: [`ETH_SECONDS_PER_FRAME`] when the
/// file name starts with `biwi_eth` (all its splits), else [`SECONDS_PER_FRAME`].
pub fn seconds_per_frame_for(path: &Path) -> f64 {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    if name.starts_with("biwi_eth") { ETH_SECONDS_PER_FRAME } else { SECONDS_PER_FRAME }
}

/// Loads a sgan file; `t = frame · seconds_per_frame` (s), `(x, y)` in metres. All agents
/// are [`AgentLabel::Pedestrian`].
pub fn load_sgan(path: &Path, seconds_per_frame: f64) -> Result<Vec<Track>> {
    parse_sgan(path, &text::read(path)?, seconds_per_frame)
}

/// [`load_sgan`] on text already read; `path` names the file in errors.
pub fn parse_sgan(path: &Path, s: &str, seconds_per_frame: f64) -> Result<Vec<Track>> {
    let mut rows = Vec::new();
    for (ln, line) in text::lines(s) {
        let t = text::tokens(path, ln, line, 4, false)?;
        let frame = text::int(path, ln, 1, t[0])?;
        let id = text::int(path, ln, 2, t[1])?;
        let x = text::num(path, ln, 3, t[2])?;
        let y = text::num(path, ln, 4, t[3])?;
        rows.push((ln, id, AgentLabel::Pedestrian, frame as f64 * seconds_per_frame, [x, y]));
    }
    group_tracks(path, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_tabs_crlf_spaces_no_final_newline() {
        let body = "0.0\t1.0\t13.4487205051\t3.93788669527\r\n10.0\t1.0\t13.3\t3.9\r\n0.0  2.0   1.5 \t 2.5";
        let p = text::temp_file("sgan_ok", "crowds_zara01.txt", body.as_bytes());
        let tr = load_sgan(&p, seconds_per_frame_for(&p)).unwrap();
        assert_eq!(tr.len(), 2);
        assert_eq!(tr[0].samples, vec![(0.0, [13.4487205051, 3.93788669527]), (0.4, [13.3, 3.9])]);
        assert_eq!(tr[1].samples, vec![(0.0, [1.5, 2.5])]);
    }

    #[test]
    fn eth_timing_by_name() {
        assert_eq!(seconds_per_frame_for(Path::new("x/biwi_eth_train.txt")), ETH_SECONDS_PER_FRAME);
        assert_eq!(seconds_per_frame_for(Path::new("x/biwi_hotel.txt")), SECONDS_PER_FRAME);
    }

    #[test]
    fn malformed_line_names_file_and_line() {
        let p = text::temp_file("sgan_bad", "f.txt", b"0\t1\t1.0\t2.0\n10\t1.5\t1.0\t2.0\n");
        let e = format!("{:#}", load_sgan(&p, 0.04).unwrap_err());
        assert!(e.contains("f.txt:2:") && e.contains("integer"), "{e}");
        let p = text::temp_file("sgan_nan", "f.txt", b"0\t1\t1.0\t2.0\r\n10\t1\tnan\t2.0");
        let e = format!("{:#}", load_sgan(&p, 0.04).unwrap_err());
        assert!(e.contains("f.txt:2:") && e.contains("not finite"), "{e}");
        let p = text::temp_file("sgan_cols", "f.txt", b"0\t1\t1.0\t2.0\t7\n");
        let e = format!("{:#}", load_sgan(&p, 0.04).unwrap_err());
        assert!(e.contains("f.txt:1:") && e.contains("expected 4 columns"), "{e}");
    }
}
