//! `flowmppi export`: a trained checkpoint → the blob format of `flowmppi_core::prior::blob`.

use super::config::Config;
use super::trainer::{load_net, sorted_vars};
use anyhow::{Context, Result, bail, ensure};
use candle_core::Device;
use flowmppi_core::prior::blob::{self, TensorSpec};
use flowmppi_core::prior::quant::quantize_row;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Arguments of `flowmppi export`.
#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    /// Checkpoint weights (`runs/<name>/model.safetensors`) or the run directory.
    #[arg(long)]
    pub checkpoint: PathBuf,
    /// The config the checkpoint was trained with.
    #[arg(long)]
    pub config: PathBuf,
    /// Output blob (`models/<name>.fmb`).
    #[arg(long)]
    pub out: PathBuf,
    /// `int8` (per-channel scales), `f32`, or `both` (`<out>` int8 and `<stem>.f32.fmb` f32).
    #[arg(long, default_value = "both")]
    pub precision: String,
}

/// Full VarMap name of a tensor spec.
pub fn var_name(arch: u8, s: &TensorSpec) -> String {
    match s.layer {
        Some(l) => format!("{}.{l}.{}", if arch == blob::ARCH_MLP { "layers" } else { "enc" }, s.name),
        None => s.name.to_string(),
    }
}

/// Builds a blob from named row-major `f32` tensors (`int8` quantizes every matrix per row).
pub fn build_blob(arch: u8, hp: &[u32], tensors: &HashMap<String, Vec<f32>>, int8: bool) -> Result<Vec<u8>> {
    let mut specs = Vec::new();
    blob::tensor_specs(arch, hp, |s| specs.push(s)).map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut out = Vec::new();
    out.extend_from_slice(&blob::MAGIC);
    out.extend_from_slice(&blob::VERSION.to_le_bytes());
    out.push(arch);
    out.push(if int8 { blob::FORMAT_INT8 } else { blob::FORMAT_F32 });
    out.extend_from_slice(&0u32.to_le_bytes()); // total length, patched below
    out.extend_from_slice(&(hp.len() as u32).to_le_bytes());
    for h in hp {
        out.extend_from_slice(&h.to_le_bytes());
    }
    out.extend_from_slice(&(specs.len() as u32).to_le_bytes());
    for s in &specs {
        let name = var_name(arch, s);
        let t = tensors.get(&name).with_context(|| format!("checkpoint lacks {name}"))?;
        let (r, c) = (s.rows as usize, s.cols as usize);
        ensure!(t.len() == r * c, "{name} has {} values, the format wants {r}×{c}", t.len());
        let kind = match (s.matrix, int8) {
            (false, _) => blob::KIND_VECTOR,
            (true, false) => blob::KIND_F32_MATRIX,
            (true, true) => blob::KIND_I8_MATRIX,
        };
        out.extend_from_slice(&[kind, 0, 0, 0]);
        out.extend_from_slice(&s.rows.to_le_bytes());
        out.extend_from_slice(&s.cols.to_le_bytes());
        if kind == blob::KIND_I8_MATRIX {
            let mut codes = vec![0i8; r * c];
            let mut scales = Vec::with_capacity(r);
            for (row, q) in t.chunks_exact(c).zip(codes.chunks_exact_mut(c)) {
                scales.push(quantize_row(row, q));
            }
            for sc in scales {
                out.extend_from_slice(&sc.to_le_bytes());
            }
            out.extend(codes.iter().map(|&q| q as u8));
            out.resize(out.len() + (4 - (r * c) % 4) % 4, 0);
        } else {
            for v in t {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    let total = (out.len() + 4) as u32;
    out[8..12].copy_from_slice(&total.to_le_bytes());
    let h = blob::fnv1a32(&out);
    out.extend_from_slice(&h.to_le_bytes());
    Ok(out)
}

/// The named tensors of a VarMap, flattened row-major.
pub fn varmap_tensors(vm: &candle_nn::VarMap) -> Result<HashMap<String, Vec<f32>>> {
    let mut m = HashMap::new();
    for (n, v) in sorted_vars(vm) {
        m.insert(n, v.as_tensor().flatten_all()?.to_vec1::<f32>()?);
    }
    Ok(m)
}

/// The named tensors of a checkpoint, flattened row-major.
pub fn checkpoint_tensors(cfg: &Config, weights: &Path) -> Result<HashMap<String, Vec<f32>>> {
    let (vm, _net) = load_net(&cfg.arch()?, weights, &Device::Cpu)?;
    varmap_tensors(&vm)
}

/// The f32 sibling of an int8 blob path: `x/name.fmb` → `x/name.f32.fmb`.
pub fn f32_path(p: &Path) -> PathBuf {
    let stem = p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    p.with_file_name(format!("{stem}.f32.fmb"))
}

/// Runs the export.
pub fn run(a: &ExportArgs) -> Result<()> {
    let cfg = Config::load(&a.config)?;
    let weights = if a.checkpoint.is_dir() { a.checkpoint.join("model.safetensors") } else { a.checkpoint.clone() };
    let tensors = checkpoint_tensors(&cfg, &weights)?;
    let (arch, hp) = cfg.blob_hparams()?;
    let targets: Vec<(PathBuf, bool)> = match a.precision.as_str() {
        "int8" => vec![(a.out.clone(), true)],
        "f32" => vec![(a.out.clone(), false)],
        "both" => vec![(a.out.clone(), true), (f32_path(&a.out), false)],
        p => bail!("--precision {p:?}: use int8, f32 or both"),
    };
    for (path, _) in &targets {
        crate::output::check_writable(path)?;
    }
    for (path, int8) in targets {
        let bytes = build_blob(arch, &hp, &tensors, int8)?;
        let field = flowmppi_core::prior::Field::from_blob(&bytes).map_err(|e| anyhow::anyhow!("self-check: {e}"))?;
        crate::output::write_atomic(&path, &bytes)?;
        println!(
            "{}: {} {}, {} parameters, {} MACs at L=80, {:.1} KiB",
            path.display(),
            cfg.arch,
            if int8 { "int8" } else { "f32" },
            field.param_count(),
            field.macs(80),
            bytes.len() as f64 / 1024.0
        );
    }
    Ok(())
}
