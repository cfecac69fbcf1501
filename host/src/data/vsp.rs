//! UCY Crowds-by-Example `annotation.vsp` spline files.
//!
//! Layout: the first line is `<n> - the number of splines`; each spline is a line
//! `<N> - Num of control points` followed by N lines `x y frame gaze_deg [- comment]`, with
//! x, y in **pixels, (0, 0) at the image centre** (720×576 video) and frame numbers at
//! **25 fps**, control points at irregular frames. Anything after the last spline (the
//! obstacle sections of students03) is ignored.
//!
//! Positions become metres through a 3×3 homography `[x y w]ᵀ = H·[u v 1]ᵀ`. With
//! [`UCY_SGAN_H`] (the diagonal of `crowds_raw/students03/H.txt`) the result is the frame of
//! the Social-GAN UCY files, which it reproduces exactly; [`read_homography`] reads any
//! `H.txt` (the Zara `H.txt` maps into OpenTraj's own world frame instead). `arxiepiskopi`
//! uses a non-pixel scale and needs its own.
//!
//! The control points are returned as samples (spline id = 1-based spline index, t = frame/25
//! s). They are up to a few seconds apart, so resample them with [`VSP_MAX_GAP`] rather than
//! the default gap limit: linear interpolation between control points is what the sgan files
//! approximate.

use super::{AgentLabel, Track, group_tracks, text};
use anyhow::{Result, bail};
use std::path::Path;

/// Video frame rate of the UCY sequences, frames per second.
pub const FPS: f64 = 25.0;

/// Largest interval between two control points that resampling should bridge (s). The UCY
/// annotators placed control points sparsely along continuous walks, so this is not a
/// tracking-gap limit.
pub const VSP_MAX_GAP: f64 = 10.0;

/// Centred pixels → sgan metres: `x = 0.02104651·u + 7.57676355`,
/// `y = 0.02386598·v + 6.87340224` (`crowds_raw/students03/H.txt`).
pub const UCY_SGAN_H: [[f64; 3]; 3] = [[0.02104651, 0.0, 7.57676355], [0.0, 0.02386598, 6.87340224], [0.0, 0.0, 1.0]];

/// Reads a 3×3 homography: three non-blank lines of three numbers.
pub fn read_homography(path: &Path) -> Result<[[f64; 3]; 3]> {
    parse_homography(path, &text::read(path)?)
}

/// [`read_homography`] on text already read; `path` names the file in errors.
pub fn parse_homography(path: &Path, s: &str) -> Result<[[f64; 3]; 3]> {
    let mut h = [[0.0; 3]; 3];
    let mut n = 0;
    for (ln, line) in text::lines(s) {
        if n == 3 {
            bail!("{}:{ln}: a homography has 3 rows; extra line {line:?}", path.display());
        }
        let t = text::tokens(path, ln, line, 3, false)?;
        for c in 0..3 {
            h[n][c] = text::num(path, ln, c + 1, t[c])?;
        }
        n += 1;
    }
    if n != 3 {
        bail!("{}: a homography has 3 rows, found {n}", path.display());
    }
    Ok(h)
}

/// Applies `h` to the point `(u, v)`; `None` when the projective scale is (near) zero.
pub fn apply_homography(h: &[[f64; 3]; 3], u: f64, v: f64) -> Option<[f64; 2]> {
    let w = h[2][0] * u + h[2][1] * v + h[2][2];
    if w.abs() < 1e-12 {
        return None;
    }
    Some([(h[0][0] * u + h[0][1] * v + h[0][2]) / w, (h[1][0] * u + h[1][1] * v + h[1][2]) / w])
}

/// Loads the splines of a `.vsp` file as tracks of their control points, mapped through `h`
/// to metres; `t = frame / 25` s. All agents are [`AgentLabel::Pedestrian`].
pub fn load_vsp(path: &Path, h: &[[f64; 3]; 3]) -> Result<Vec<Track>> {
    parse_vsp(path, &text::read(path)?, h)
}

/// [`load_vsp`] on text already read; `path` names the file in errors.
pub fn parse_vsp(path: &Path, s: &str, h: &[[f64; 3]; 3]) -> Result<Vec<Track>> {
    let mut it = text::lines(s);
    let count = |it: &mut dyn Iterator<Item = (usize, &str)>, what: &str| -> Result<(usize, usize)> {
        let Some((ln, line)) = it.next() else { bail!("{}: file ends before the {what}", path.display()) };
        let first = line.split_whitespace().next().unwrap_or("");
        match first.parse::<usize>() {
            Ok(n) => Ok((ln, n)),
            Err(_) => bail!("{}:{ln}: expected the {what}, found {line:?}", path.display()),
        }
    };
    let (_, n_splines) = count(&mut it, "number of splines")?;
    let mut rows = Vec::new();
    for k in 1..=n_splines {
        let (ln0, n_points) = count(&mut it, &format!("control-point count of spline {k}"))?;
        if n_points == 0 {
            bail!("{}:{ln0}: spline {k} has no control points", path.display());
        }
        for _ in 0..n_points {
            let Some((ln, line)) = it.next() else {
                bail!("{}: file ends inside spline {k} (started on line {ln0})", path.display())
            };
            let t = text::tokens(path, ln, line, 4, true)?;
            let u = text::num(path, ln, 1, t[0])?;
            let v = text::num(path, ln, 2, t[1])?;
            let frame = text::int(path, ln, 3, t[2])?;
            text::num(path, ln, 4, t[3])?;
            let Some(p) = apply_homography(h, u, v) else {
                bail!("{}:{ln}: the homography sends ({u}, {v}) to infinity", path.display())
            };
            rows.push((ln, k as i64, AgentLabel::Pedestrian, frame as f64 / FPS, p));
        }
    }
    group_tracks(path, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "2 - the number of splines\r\n\
        2 - Num of control points\r\n\
        279.000000 -123.000000 0 87.397438 - (2D point, m_id)\r\n\
        218.000000\t-123.000000  25 90.000000 - (2D point, m_id)\r\n\
        1 - Num of control points\r\n\
        0 0 50 0\r\n\
        7 - number of line obstacles\r\n\
        -379.000000 -300.000000 380.000000 -300.000000 1 - left(x,y) right(x,y), type";

    #[test]
    fn parses_and_maps_to_sgan_metres() {
        let p = text::temp_file("vsp_ok", "annotation.vsp", GOOD.as_bytes());
        let tr = load_vsp(&p, &UCY_SGAN_H).unwrap();
        assert_eq!(tr.len(), 2);
        assert_eq!(tr[0].samples.len(), 2);
        // zara01 ped 1 at frame 0 in crowds_zara01.txt: 13.4487205051 3.93788669527 (the sgan
        // files used a slightly more precise x scale: 2e-5 m off here).
        let (t0, p0) = tr[0].samples[0];
        assert_eq!(t0, 0.0);
        assert!((p0[0] - 13.4487205051).abs() < 1e-4 && (p0[1] - 3.93788669527).abs() < 1e-6, "{p0:?}");
        assert!((tr[0].samples[1].0 - 1.0).abs() < 1e-12);
        assert_eq!(tr[1].samples, vec![(2.0, [7.57676355, 6.87340224])]);
    }

    #[test]
    fn malformed_and_truncated() {
        let bad = GOOD.replace("218.000000\t-123.000000  25", "218.000000\t-123.000000  2x5");
        let p = text::temp_file("vsp_bad", "annotation.vsp", bad.as_bytes());
        let e = format!("{:#}", load_vsp(&p, &UCY_SGAN_H).unwrap_err());
        assert!(e.contains("annotation.vsp:4:") && e.contains("column 3"), "{e}");
        let p = text::temp_file("vsp_trunc", "annotation.vsp", b"1 - the number of splines\n3 - Num\n1 2 3 4\n");
        let e = format!("{:#}", load_vsp(&p, &UCY_SGAN_H).unwrap_err());
        assert!(e.contains("annotation.vsp") && e.contains("ends inside spline 1"), "{e}");
    }

    #[test]
    fn homography_file() {
        let p =
            text::temp_file("vsp_h", "H.txt", b"0.02104651 0.         7.57676355\n0. 0.02386598 6.87340224\r\n0 0 1");
        assert_eq!(read_homography(&p).unwrap(), UCY_SGAN_H);
        let p = text::temp_file("vsp_h2", "H.txt", b"1 0 0\n0 1\n0 0 1\n");
        let e = format!("{:#}", read_homography(&p).unwrap_err());
        assert!(e.contains("H.txt:2:"), "{e}");
    }
}
