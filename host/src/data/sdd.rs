//! Stanford Drone Dataset raw annotations and `estimated_scales.yaml`.
//!
//! `annotations.txt`: space-separated `track_id xmin ymin xmax ymax frame lost occluded
//! generated "label"`, boxes in **pixels** of the top-down video (x right, y **down**), frame
//! step 1 at **29.97 fps** ([`FPS`]). A sample is the box centre times the video's metres per
//! pixel; `t = frame / 29.97` s. Rows with `lost = 1` (the agent is outside the view) are
//! dropped; `occluded` and `generated` (interpolated by the annotators) rows are kept. The
//! world frame is the image frame in metres, so it is mirrored (left-handed) with respect to
//! the ground seen from above; that does not matter for replay.
//!
//! `estimated_scales.yaml` (metres per pixel per video) has a fixed, simple structure that
//! [`read_scales`] parses without a YAML crate:
//!
//! ```text
//! scene:
//!    videoK:
//!       scale: 0.038392063
//!       certainty: 1.0
//! ```

use super::{AgentLabel, Track, group_tracks, text};
use anyhow::{Result, bail};
use std::collections::BTreeMap;
use std::path::Path;

/// SDD video frame rate, frames per second.
pub const FPS: f64 = 29.97;

/// One video's entry of `estimated_scales.yaml`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale {
    /// Metres per pixel.
    pub metres_per_pixel: f64,
    /// The estimate's certainty (1.0 measured; 0.0 a guess for hyang 13/14).
    pub certainty: f64,
}

/// What [`load_annotations`] read, besides the tracks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AnnotationStats {
    /// Non-blank lines read.
    pub rows: usize,
    /// `lost = 1` rows dropped.
    pub lost: usize,
}

/// Loads an SDD `annotations.txt` in metres (`metres_per_pixel` from [`read_scales`]).
pub fn load_annotations(path: &Path, metres_per_pixel: f64) -> Result<Vec<Track>> {
    load_annotations_counted(path, metres_per_pixel).map(|(t, _)| t)
}

/// [`load_annotations`] that also reports the rows read and the `lost` rows dropped.
pub fn load_annotations_counted(path: &Path, metres_per_pixel: f64) -> Result<(Vec<Track>, AnnotationStats)> {
    if !(metres_per_pixel.is_finite() && metres_per_pixel > 0.0) {
        bail!("{}: metres per pixel must be positive, got {metres_per_pixel}", path.display());
    }
    parse_annotations(path, &text::read(path)?, metres_per_pixel)
}

/// [`load_annotations_counted`] on text already read; `path` names the file in errors.
pub fn parse_annotations(path: &Path, s: &str, metres_per_pixel: f64) -> Result<(Vec<Track>, AnnotationStats)> {
    if !(metres_per_pixel.is_finite() && metres_per_pixel > 0.0) {
        bail!("{}: metres per pixel must be positive, got {metres_per_pixel}", path.display());
    }
    let mut rows = Vec::new();
    let mut stats = AnnotationStats::default();
    for (ln, line) in text::lines(s) {
        stats.rows += 1;
        let t = text::tokens(path, ln, line, 10, false)?;
        let id = text::int(path, ln, 1, t[0])?;
        let mut b = [0.0; 4];
        for (c, v) in b.iter_mut().enumerate() {
            *v = text::num(path, ln, c + 2, t[c + 1])?;
        }
        let frame = text::int(path, ln, 6, t[5])?;
        let mut flags = [false; 3];
        for (c, f) in flags.iter_mut().enumerate() {
            *f = match t[6 + c] {
                "0" => false,
                "1" => true,
                other => bail!("{}:{ln}: column {} must be 0 or 1, found {other:?}", path.display(), c + 7),
            };
        }
        let name = t[9].trim_matches('"');
        let Some(label) = AgentLabel::from_name(name).filter(|l| *l != AgentLabel::Unknown) else {
            bail!("{}:{ln}: unknown label {:?}", path.display(), t[9]);
        };
        if b[2] < b[0] || b[3] < b[1] {
            bail!("{}:{ln}: box has xmax < xmin or ymax < ymin", path.display());
        }
        if flags[0] {
            stats.lost += 1;
            continue;
        }
        let p = [0.5 * (b[0] + b[2]) * metres_per_pixel, 0.5 * (b[1] + b[3]) * metres_per_pixel];
        rows.push((ln, id, label, frame as f64 / FPS, p));
    }
    Ok((group_tracks(path, rows)?, stats))
}

/// Parses `estimated_scales.yaml` into `(scene, video) → Scale` (e.g. `("gates", "video2")`).
pub fn read_scales(path: &Path) -> Result<BTreeMap<(String, String), Scale>> {
    parse_scales(path, &text::read(path)?)
}

/// [`read_scales`] on text already read; `path` names the file in errors.
pub fn parse_scales(path: &Path, s: &str) -> Result<BTreeMap<(String, String), Scale>> {
    let mut out = BTreeMap::new();
    let mut scene: Option<String> = None;
    let mut video: Option<(usize, String, Option<f64>, Option<f64>)> = None;
    let mut finish = |video: &mut Option<(usize, String, Option<f64>, Option<f64>)>,
                      scene: &Option<String>|
     -> Result<()> {
        if let Some((ln, v, sc, ce)) = video.take() {
            let (Some(sc), Some(scene)) = (sc, scene) else { bail!("{}:{ln}: video {v} has no scale", path.display()) };
            if sc <= 0.0 {
                bail!("{}:{ln}: video {v} has a non-positive scale {sc}", path.display());
            }
            out.insert((scene.clone(), v), Scale { metres_per_pixel: sc, certainty: ce.unwrap_or(1.0) });
        }
        Ok(())
    };
    for (ln, raw) in text::lines(s) {
        let line = raw.split('#').next().unwrap_or("").trim_end();
        if line.trim().is_empty() {
            continue;
        }
        let indent = line.len() - line.trim_start().len();
        let body = line.trim();
        let Some((key, value)) = body.split_once(':') else {
            bail!("{}:{ln}: expected `key:` or `key: value`, found {raw:?}", path.display());
        };
        let (key, value) = (key.trim(), value.trim());
        match (indent, value.is_empty()) {
            (0, true) => {
                finish(&mut video, &scene)?;
                scene = Some(key.to_string());
            }
            (i, true) if i > 0 => {
                finish(&mut video, &scene)?;
                if scene.is_none() {
                    bail!("{}:{ln}: video {key} outside a scene", path.display());
                }
                video = Some((ln, key.to_string(), None, None));
            }
            (i, false) if i > 0 => {
                let Some(v) = video.as_mut() else { bail!("{}:{ln}: {key} outside a video", path.display()) };
                let x = text::num(path, ln, 2, value)?;
                match key {
                    "scale" => v.2 = Some(x),
                    "certainty" => v.3 = Some(x),
                    _ => bail!("{}:{ln}: unknown key {key:?}", path.display()),
                }
            }
            _ => bail!("{}:{ln}: unexpected line {raw:?}", path.display()),
        }
    }
    finish(&mut video, &scene)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn annotations_centres_lost_labels() {
        let body = "0 793 1035 835 1097 6500 1 0 0 \"Pedestrian\"\r\n\
                    0 793 1035 835 1097 6501 0 0 1 \"Pedestrian\"\r\n\
                    0\t795  1035 837 1097 6502 0 1 0 \"Pedestrian\"\r\n\
                    7 10 20 30 40 3 0 0 0 \"Biker\"";
        let p = text::temp_file("sdd_ok", "annotations.txt", body.as_bytes());
        let (tr, st) = load_annotations_counted(&p, 0.5).unwrap();
        assert_eq!(st, AnnotationStats { rows: 4, lost: 1 });
        assert_eq!(tr.len(), 2);
        assert_eq!(tr[0].label, AgentLabel::Pedestrian);
        assert_eq!(tr[0].samples.len(), 2, "the lost row is dropped");
        assert!((tr[0].samples[0].0 - 6501.0 / 29.97).abs() < 1e-12);
        assert_eq!(tr[0].samples[0].1, [407.0, 533.0]);
        assert_eq!(tr[1].label, AgentLabel::Biker);
        assert_eq!(tr[1].samples, vec![(3.0 / 29.97, [10.0, 15.0])]);
    }

    #[test]
    fn annotations_malformed() {
        let p = text::temp_file(
            "sdd_bad",
            "annotations.txt",
            b"0 1 2 3 4 5 0 0 0 \"Pedestrian\"\n0 1 2 3 4 6 0 2 0 \"Pedestrian\"\n",
        );
        let e = format!("{:#}", load_annotations(&p, 0.04).unwrap_err());
        assert!(e.contains("annotations.txt:2:") && e.contains("column 8"), "{e}");
        let p = text::temp_file("sdd_lbl", "annotations.txt", b"0 1 2 3 4 5 0 0 0 \"Unicorn\"");
        let e = format!("{:#}", load_annotations(&p, 0.04).unwrap_err());
        assert!(e.contains("annotations.txt:1:") && e.contains("Unicorn"), "{e}");
        let p = text::temp_file(
            "sdd_mix",
            "annotations.txt",
            b"0 1 2 3 4 5 0 0 0 \"Biker\"\r\n0 1 2 3 4 6 0 0 0 \"Cart\"\r\n",
        );
        let e = format!("{:#}", load_annotations(&p, 0.04).unwrap_err());
        assert!(e.contains("annotations.txt:2:") && e.contains("labelled"), "{e}");
    }

    #[test]
    fn scales_yaml() {
        let body = "bookstore:\r\n   video0:\r\n      scale: 0.038392063\r\n      certainty: 1.0\r\n\r\n\
                    hyang:\n\tvideo13:\n\t\tscale: 0.03\n\t\tcertainty: 0.0\n   video14:\n      scale: 0.031";
        let p = text::temp_file("sdd_yaml", "estimated_scales.yaml", body.as_bytes());
        let s = read_scales(&p).unwrap();
        assert_eq!(s.len(), 3);
        assert_eq!(s[&("bookstore".into(), "video0".into())], Scale { metres_per_pixel: 0.038392063, certainty: 1.0 });
        assert_eq!(s[&("hyang".into(), "video13".into())].certainty, 0.0);
        assert_eq!(s[&("hyang".into(), "video14".into())].metres_per_pixel, 0.031);
        let p = text::temp_file("sdd_yaml_bad", "estimated_scales.yaml", b"a:\n  video0:\n    scale: zz\n");
        let e = format!("{:#}", read_scales(&p).unwrap_err());
        assert!(e.contains("estimated_scales.yaml:3:"), "{e}");
        let p = text::temp_file("sdd_yaml_noscale", "estimated_scales.yaml", b"a:\n  video0:\n    certainty: 1\nb:\n");
        let e = format!("{:#}", read_scales(&p).unwrap_err());
        assert!(e.contains("estimated_scales.yaml:2:") && e.contains("no scale"), "{e}");
    }
}
