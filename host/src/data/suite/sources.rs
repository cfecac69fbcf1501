//! The inputs of the suites: the UCY Social-GAN files, the SDD raw annotations, any
//! Social-GAN-format file.

use super::{Source, Suite, SuiteRule, build_suite};
use crate::data::{sdd, sgan};
use anyhow::{Context, Result, bail, ensure};
use std::path::Path;

/// The UCY scenes of the UCY suite, Social-GAN files under `ucy/sgan/all_data/`.
pub const UCY_FILES: [&str; 4] = ["crowds_zara01.txt", "crowds_zara02.txt", "students001.txt", "students003.txt"];

/// The UCY suite: [`UCY_FILES`] under `data_dir/ucy/sgan/all_data/` (0.4 s per row).
pub fn build_ucy_suite(data_dir: &Path, n: usize, rule: &SuiteRule) -> Result<Suite> {
    let mut sources = Vec::new();
    for f in UCY_FILES {
        let path = data_dir.join("ucy/sgan/all_data").join(f);
        let tracks = sgan::load_sgan(&path, sgan::SECONDS_PER_FRAME)?;
        let name = f.trim_end_matches(".txt").trim_start_matches("crowds_").to_string();
        sources.push(Source { name, tracks });
    }
    Ok(build_suite("ucy", &sources, n, rule))
}

/// The SDD directory under `data_dir`: `data_dir/sdd` in a layout like `shared/data`, or
/// `data_dir` itself when it holds `estimated_scales.yaml` (a directory laid out like
/// `shared/data/sdd`: `annotations/<scene>/<video>/annotations.txt` and the scales).
///
/// # Errors
/// Neither layout is there.
pub fn sdd_root(data_dir: &Path) -> Result<std::path::PathBuf> {
    for dir in [data_dir.join("sdd"), data_dir.to_path_buf()] {
        if dir.join("estimated_scales.yaml").is_file() {
            return Ok(dir);
        }
    }
    bail!(
        "{}: no SDD data: expected estimated_scales.yaml and annotations/<scene>/<video>/annotations.txt there \
         or in its sdd/ subdirectory",
        data_dir.display()
    )
}

/// The SDD raw videos a suite uses: every `annotations/<scene>/<video>/annotations.txt`
/// of [`sdd_root`] whose `estimated_scales.yaml` entry has certainty > 0, in (scene, video
/// number) order, with their scales.
pub fn sdd_videos(data_dir: &Path) -> Result<Vec<(String, std::path::PathBuf, sdd::Scale)>> {
    let sdd_dir = sdd_root(data_dir)?;
    let scales = sdd::read_scales(&sdd_dir.join("estimated_scales.yaml"))?;
    let root = sdd_dir.join("annotations");
    let mut out = Vec::new();
    let mut scenes: Vec<_> = std::fs::read_dir(&root)
        .with_context(|| format!("listing {}", root.display()))?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    scenes.sort();
    for scene in scenes {
        let dir = root.join(&scene);
        let mut videos: Vec<(u32, String)> = std::fs::read_dir(&dir)
            .with_context(|| format!("listing {}", dir.display()))?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter_map(|v| v.strip_prefix("video").and_then(|k| k.parse().ok()).map(|k| (k, v.clone())))
            .collect();
        videos.sort();
        for (_, video) in videos {
            let file = dir.join(&video).join("annotations.txt");
            if !file.is_file() {
                continue;
            }
            let Some(scale) = scales.get(&(scene.clone(), video.clone())) else {
                bail!("{}: no scale for {scene}/{video} in estimated_scales.yaml", file.display())
            };
            if scale.certainty > 0.0 {
                out.push((format!("{scene}/{video}"), file, *scale));
            }
        }
    }
    Ok(out)
}

/// The SDD suite from the raw annotations ([`sdd_videos`]).
pub fn build_sdd_suite(data_dir: &Path, n: usize, rule: &SuiteRule) -> Result<Suite> {
    let mut sources = Vec::new();
    for (name, file, scale) in sdd_videos(data_dir)? {
        let tracks = sdd::load_annotations(&file, scale.metres_per_pixel)?;
        sources.push(Source { name, tracks });
    }
    ensure!(!sources.is_empty(), "no SDD annotation files under {}", sdd_root(data_dir)?.join("annotations").display());
    Ok(build_suite("sdd", &sources, n, rule))
}

/// A suite of (at most) `n` scenarios from one Social-GAN format file, by the same rule, with
/// the physically right timing ([`sgan::seconds_per_frame_for`]: 0.4 s per row, or 0.667 s
/// for `biwi_eth*`). The suite and its source are named after the file stem.
pub fn build_suite_from_sgan_file(path: &Path, n: usize, rule: &SuiteRule) -> Result<Suite> {
    let tracks = sgan::load_sgan(path, sgan::seconds_per_frame_for(path))?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "replay".into());
    let name: String = stem.split_whitespace().collect::<Vec<_>>().join("_");
    let suite = build_suite(&name, &[Source { name: name.clone(), tracks }], n, rule);
    ensure!(!suite.is_empty(), "{}: no scenario passes the selection rule", path.display());
    Ok(suite)
}
