//! The model blob format (`.fmb`): what `flowmppi export` writes and [`super::Field`] reads.
//!
//! All integers and floats are little-endian. The blob needs no alignment: weights are read in
//! place, byte by byte, so a blob from `include_bytes!` (or in a microcontroller's flash) works
//! as it is.
//!
//! ```text
//! offset  size  field
//! 0       4     magic b"FMVF"
//! 4       2     format version (u16) = 1
//! 6       1     architecture: 1 = MLP, 2 = transformer
//! 7       1     weight format: 0 = all matrices f32, 1 = all matrices int8 per output channel
//! 8       4     total blob length in bytes, checksum included (u32)
//! 12      4     number of hyper-parameters H (u32)
//! 16      4·H   hyper-parameters (u32 each; the list per architecture is below)
//! ..      4     number of tensors T (u32); must equal the architecture's count
//! ..            T tensor records, in the architecture's fixed order (below):
//!                 u8 kind: 0 = f32 vector, 1 = f32 matrix, 2 = int8 matrix
//!                 3 zero bytes
//!                 u32 rows, u32 cols (a vector has cols = 1)
//!                 kind 0, 1: rows·cols f32, row-major (out × in)
//!                 kind 2:    rows f32 scales (one per output channel, w ≈ scale·q), then
//!                            rows·cols int8 codes row-major, then zero bytes up to a multiple of 4
//! end−4   4     FNV-1a 32-bit hash of every byte before it (u32)
//! ```
//!
//! Hyper-parameters and tensor order (`weight`/`bias` are a linear layer's `W` (out × in) and
//! `b`; `M` = matrix record, `V` = vector record):
//!
//! - **MLP** (`arch = 1`), hyper-parameters `[max_len, hidden, layers, n_freq]` for a flow
//!   field (velocity), `[…, 1]` for a flow field that predicts the end point `z1`, or
//!   `[…, 2, T, s·10⁶]` for an x0-predicting diffusion model with that cosine schedule
//!   ([`super::diffusion`]); the tensors are the same for all three, with
//!   `E = 2·n_freq + 1` conditioning features: for `i` in `0..layers`:
//!   `layers.i.weight` M (hidden × in_i, `in_0 = 2·max_len + 2`, else hidden),
//!   `layers.i.bias` V (hidden), `layers.i.cond.weight` M (hidden × E),
//!   `layers.i.gain.weight` M (hidden × E); then
//!   `out.weight` M (2·max_len × hidden), `out.bias` V (2·max_len), `skip.weight` M
//!   (2·max_len × E), `skip.bias` V (2·max_len).
//! - **Transformer** (`arch = 2`), hyper-parameters
//!   `[max_len, d_model, layers, heads, d_ff, n_freq, d_time]`: `traj_in`, `start_in`,
//!   `goal_in` (each weight M d × 2, bias V d); `time1` (M d_time × 2·n_freq, V d_time);
//!   `time2` (M d × d_time, V d); for `l` in `0..layers`: `enc.l.time` (M d × d, V d),
//!   `enc.l.ln1.weight` V d, `enc.l.ln1.bias` V d, `enc.l.qkv` (M 3d × d, V 3d),
//!   `enc.l.proj` (M d × d, V d), `enc.l.ln2.weight` V d, `enc.l.ln2.bias` V d,
//!   `enc.l.ff1` (M d_ff × d, V d_ff), `enc.l.ff2` (M d × d_ff, V d); then `ln_f.weight` V d,
//!   `ln_f.bias` V d, `out` (M 2 × d, V 2).
//!
//! [`tensor_specs`] lists the same order programmatically (the exporter uses it), so the
//! writer and the reader cannot drift apart silently; a round-trip test checks both.

use super::diffusion::{DiffusionSchedule, Objective};
use super::quant::{F32s, Linear, Matrix, Weights};
use crate::BlobError;

/// Blob magic.
pub const MAGIC: [u8; 4] = *b"FMVF";
/// Blob format version this core reads and writes.
pub const VERSION: u16 = 1;
/// Architecture tag of the MLP velocity field.
pub const ARCH_MLP: u8 = 1;
/// Architecture tag of the transformer velocity field.
pub const ARCH_TRANSFORMER: u8 = 2;
/// Weight format: every matrix `f32`.
pub const FORMAT_F32: u8 = 0;
/// Weight format: every matrix `int8` with one `f32` scale per output channel.
pub const FORMAT_INT8: u8 = 1;
/// Tensor record kind: `f32` vector.
pub const KIND_VECTOR: u8 = 0;
/// Tensor record kind: `f32` matrix.
pub const KIND_F32_MATRIX: u8 = 1;
/// Tensor record kind: `int8` matrix with per-row scales.
pub const KIND_I8_MATRIX: u8 = 2;
/// Number of hyper-parameters of the MLP flow field.
pub const MLP_HPARAMS: usize = 4;
/// Most hyper-parameters of an MLP: the flow field's four, then an objective code
/// ([`OBJECTIVE_FLOW_ENDPOINT`], or [`OBJECTIVE_DIFFUSION`] followed by the training noise
/// levels `T` and the cosine offset `s` in millionths; [`super::diffusion`]).
pub const MLP_MAX_HPARAMS: usize = 7;
/// Objective code of an MLP that predicts the flow's end point `z1` instead of its velocity
/// (5 hyper-parameters).
pub const OBJECTIVE_FLOW_ENDPOINT: u32 = 1;
/// Objective code of an x0-predicting diffusion MLP (7 hyper-parameters).
pub const OBJECTIVE_DIFFUSION: u32 = 2;
/// Number of hyper-parameters of the transformer.
pub const TRANSFORMER_HPARAMS: usize = 7;
/// Largest dimension (sequence length, width) a blob may declare; guards size arithmetic.
pub const MAX_DIM: u32 = 4096;

/// FNV-1a, 32 bit, of `bytes`.
pub fn fnv1a32(bytes: &[u8]) -> u32 {
    let mut h: u32 = 0x811c_9dc5;
    for &b in bytes {
        h ^= b as u32;
        h = h.wrapping_mul(0x0100_0193);
    }
    h
}

/// One tensor of an architecture, in blob order (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TensorSpec {
    /// Layer index for per-layer tensors (`layers.i.…` / `enc.i.…`), else `None`.
    pub layer: Option<u16>,
    /// Name inside the layer (`weight`, `cond.weight`, `qkv.bias`, …) or the full name.
    pub name: &'static str,
    /// Rows (output channels) of a matrix, or the length of a vector.
    pub rows: u32,
    /// Columns (inputs) of a matrix; 1 for a vector.
    pub cols: u32,
    /// `true` for a weight matrix (stored as f32 or int8), `false` for an f32 vector.
    pub matrix: bool,
}

impl TensorSpec {
    const fn m(layer: Option<u16>, name: &'static str, rows: u32, cols: u32) -> Self {
        Self { layer, name, rows, cols, matrix: true }
    }
    const fn v(layer: Option<u16>, name: &'static str, rows: u32) -> Self {
        Self { layer, name, rows, cols: 1, matrix: false }
    }
}

/// Calls `f` for every tensor of architecture `arch` with hyper-parameters `hp`, in blob order.
///
/// The prefix of a per-layer tensor is `layers` for the MLP and `enc` for the transformer
/// (full name `prefix.layer.name`). Returns [`BlobError::Architecture`] for an unknown
/// architecture, [`BlobError::Hyperparameters`] or [`BlobError::Capacity`] for
/// hyper-parameters out of range.
pub fn tensor_specs(arch: u8, hp: &[u32], mut f: impl FnMut(TensorSpec)) -> Result<(), BlobError> {
    match arch {
        ARCH_MLP => {
            let h = check_mlp(hp)?;
            let e = 2 * h.n_freq + 1;
            for i in 0..h.layers {
                let cin = if i == 0 { 2 * h.max_len + 2 } else { h.hidden };
                let l = Some(i as u16);
                f(TensorSpec::m(l, "weight", h.hidden as u32, cin as u32));
                f(TensorSpec::v(l, "bias", h.hidden as u32));
                f(TensorSpec::m(l, "cond.weight", h.hidden as u32, e as u32));
                f(TensorSpec::m(l, "gain.weight", h.hidden as u32, e as u32));
            }
            f(TensorSpec::m(None, "out.weight", 2 * h.max_len as u32, h.hidden as u32));
            f(TensorSpec::v(None, "out.bias", 2 * h.max_len as u32));
            f(TensorSpec::m(None, "skip.weight", 2 * h.max_len as u32, e as u32));
            f(TensorSpec::v(None, "skip.bias", 2 * h.max_len as u32));
        }
        ARCH_TRANSFORMER => {
            let h = check_transformer(hp)?;
            let (d, dff, dt) = (h.d as u32, h.d_ff as u32, h.d_time as u32);
            for (w, b) in [
                ("traj_in.weight", "traj_in.bias"),
                ("start_in.weight", "start_in.bias"),
                ("goal_in.weight", "goal_in.bias"),
            ] {
                f(TensorSpec::m(None, w, d, 2));
                f(TensorSpec::v(None, b, d));
            }
            f(TensorSpec::m(None, "time1.weight", dt, 2 * h.n_freq as u32));
            f(TensorSpec::v(None, "time1.bias", dt));
            f(TensorSpec::m(None, "time2.weight", d, dt));
            f(TensorSpec::v(None, "time2.bias", d));
            for i in 0..h.layers {
                let l = Some(i as u16);
                f(TensorSpec::m(l, "time.weight", d, d));
                f(TensorSpec::v(l, "time.bias", d));
                f(TensorSpec::v(l, "ln1.weight", d));
                f(TensorSpec::v(l, "ln1.bias", d));
                f(TensorSpec::m(l, "qkv.weight", 3 * d, d));
                f(TensorSpec::v(l, "qkv.bias", 3 * d));
                f(TensorSpec::m(l, "proj.weight", d, d));
                f(TensorSpec::v(l, "proj.bias", d));
                f(TensorSpec::v(l, "ln2.weight", d));
                f(TensorSpec::v(l, "ln2.bias", d));
                f(TensorSpec::m(l, "ff1.weight", dff, d));
                f(TensorSpec::v(l, "ff1.bias", dff));
                f(TensorSpec::m(l, "ff2.weight", d, dff));
                f(TensorSpec::v(l, "ff2.bias", d));
            }
            f(TensorSpec::v(None, "ln_f.weight", d));
            f(TensorSpec::v(None, "ln_f.bias", d));
            f(TensorSpec::m(None, "out.weight", 2, d));
            f(TensorSpec::v(None, "out.bias", 2));
        }
        _ => return Err(BlobError::Architecture),
    }
    Ok(())
}

/// Checked hyper-parameters of the MLP.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MlpHparams {
    /// Longest sequence (inputs are zero-padded to it).
    pub max_len: usize,
    /// Width of every hidden layer.
    pub hidden: usize,
    /// Number of hidden layers (≥ 1).
    pub layers: usize,
    /// Frequencies of the flow-time embedding.
    pub n_freq: usize,
}

impl MlpHparams {
    /// Floats of scratch an evaluation at sequence length `len` needs (the planner's `W`
    /// must be at least this at `len = min(max_len, H)`): per-layer biases and gains,
    /// conditioning features, skip coefficients, then for a group of samples evaluated
    /// together (8, or 16 with AVX or AVX-512) the input, two hidden buffers, the output and the
    /// `int8` layers' packed `i16` inputs. An AVX-512 build evaluates 32 samples together
    /// where the scratch has room for that ([`MlpHparams::scratch_len_grouped`] at 32).
    pub const fn scratch_len(&self, len: usize) -> usize {
        self.scratch_len_grouped(len, super::mlp::GROUP)
    }

    /// [`MlpHparams::scratch_len`] for groups of `group` samples.
    pub const fn scratch_len_grouped(&self, len: usize, group: usize) -> usize {
        let widest = if 2 * len > self.hidden { 2 * len } else { self.hidden };
        2 * self.layers * self.hidden
            + (2 * self.n_freq + 1)
            + 2 * len
            + group * (4 * len + 2 * self.hidden + super::intdot::packed_words(widest))
    }
}

/// The hyper-parameters of the shipped `mlp-h128` model (`models/mlp-h128.toml`), for sizing
/// buffers at compile time: `MLP_H128.scratch_len(80)` floats of field scratch.
pub const MLP_H128: MlpHparams = MlpHparams { max_len: 80, hidden: 128, layers: 3, n_freq: 8 };

/// Checked hyper-parameters of the transformer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TransformerHparams {
    /// Longest trajectory (tokens = max_len + 2).
    pub max_len: usize,
    /// Token width.
    pub d: usize,
    /// Encoder layers.
    pub layers: usize,
    /// Attention heads (divides `d`).
    pub heads: usize,
    /// Hidden width of the feed-forward block.
    pub d_ff: usize,
    /// Frequencies of the flow-time embedding.
    pub n_freq: usize,
    /// Hidden width of the flow-time MLP.
    pub d_time: usize,
}

fn dim(x: u32) -> Result<usize, BlobError> {
    if x == 0 || x > MAX_DIM { Err(BlobError::Hyperparameters) } else { Ok(x as usize) }
}

pub(crate) fn check_mlp(hp: &[u32]) -> Result<MlpHparams, BlobError> {
    mlp_objective(hp)?;
    let h = MlpHparams { max_len: dim(hp[0])?, hidden: dim(hp[1])?, layers: dim(hp[2])?, n_freq: dim(hp[3])? };
    if h.layers > super::MAX_LAYERS {
        return Err(BlobError::Capacity);
    }
    if h.n_freq > 16 {
        return Err(BlobError::Hyperparameters);
    }
    Ok(h)
}

/// The training objective an MLP blob's hyper-parameters declare (see [`MLP_MAX_HPARAMS`]).
pub(crate) fn mlp_objective(hp: &[u32]) -> Result<Objective, BlobError> {
    match hp {
        [_, _, _, _] => Ok(Objective::Flow),
        [_, _, _, _, OBJECTIVE_FLOW_ENDPOINT] => Ok(Objective::FlowEndpoint),
        [_, _, _, _, OBJECTIVE_DIFFUSION, t, s] => {
            DiffusionSchedule::from_hparams(*t, *s).map(Objective::Diffusion).ok_or(BlobError::Hyperparameters)
        }
        _ => Err(BlobError::Hyperparameters),
    }
}

/// The hyper-parameters after the MLP's four that declare `objective` (what the exporter
/// writes).
pub fn objective_hparams(objective: Objective) -> heapless::Vec<u32, 3> {
    let codes: &[u32] = match objective {
        Objective::Flow => &[],
        Objective::FlowEndpoint => &[OBJECTIVE_FLOW_ENDPOINT],
        Objective::Diffusion(d) => &[OBJECTIVE_DIFFUSION, d.steps, d.s_micro()],
    };
    codes.iter().copied().collect()
}

pub(crate) fn check_transformer(hp: &[u32]) -> Result<TransformerHparams, BlobError> {
    if hp.len() != TRANSFORMER_HPARAMS {
        return Err(BlobError::Hyperparameters);
    }
    let h = TransformerHparams {
        max_len: dim(hp[0])?,
        d: dim(hp[1])?,
        layers: dim(hp[2])?,
        heads: dim(hp[3])?,
        d_ff: dim(hp[4])?,
        n_freq: dim(hp[5])?,
        d_time: dim(hp[6])?,
    };
    if h.layers > super::MAX_LAYERS {
        return Err(BlobError::Capacity);
    }
    if h.n_freq > 16 || !h.d.is_multiple_of(h.heads) || !h.d.is_multiple_of(2) {
        return Err(BlobError::Hyperparameters);
    }
    Ok(h)
}

/// The parsed, checked header of a blob.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Header<'a> {
    pub(crate) arch: u8,
    pub(crate) format: u8,
    /// Raw hyper-parameter bytes (4·H).
    hp: &'a [u8],
    /// The tensor records (between the tensor count and the checksum).
    body: &'a [u8],
    pub(crate) n_tensors: usize,
}

impl Header<'_> {
    /// Hyper-parameter `i` (`i < count`, checked by the parser).
    pub(crate) fn hp(&self, i: usize) -> u32 {
        u32_at(self.hp, 4 * i).unwrap_or(0)
    }
    pub(crate) fn n_hparams(&self) -> usize {
        self.hp.len() / 4
    }
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    let s = b.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

/// Checks magic, version, length and checksum, and splits the blob.
pub(crate) fn parse_header(blob: &[u8]) -> Result<Header<'_>, BlobError> {
    if blob.get(0..4).is_some_and(|m| m != MAGIC) {
        return Err(BlobError::Magic);
    }
    if blob.len() < 24 {
        return Err(BlobError::Length);
    }
    if u16::from_le_bytes([blob[4], blob[5]]) != VERSION {
        return Err(BlobError::Version);
    }
    let total = u32_at(blob, 8).ok_or(BlobError::Length)? as usize;
    if total != blob.len() {
        return Err(BlobError::Length);
    }
    let end = total - 4;
    let stored = u32_at(blob, end).ok_or(BlobError::Length)?;
    if fnv1a32(&blob[..end]) != stored {
        return Err(BlobError::Checksum);
    }
    let (arch, format) = (blob[6], blob[7]);
    if format != FORMAT_F32 && format != FORMAT_INT8 {
        return Err(BlobError::Format);
    }
    let nh = u32_at(blob, 12).ok_or(BlobError::Length)? as usize;
    if nh > 64 {
        return Err(BlobError::Hyperparameters);
    }
    let hp_end = 16 + 4 * nh;
    let hp = blob.get(16..hp_end).ok_or(BlobError::Truncated)?;
    let n_tensors = u32_at(blob, hp_end).ok_or(BlobError::Truncated)? as usize;
    let body = blob.get(hp_end + 4..end).ok_or(BlobError::Truncated)?;
    Ok(Header { arch, format, hp, body, n_tensors })
}

impl TransformerHparams {
    /// Floats of scratch an evaluation at sequence length `len` needs: the time features,
    /// per-layer time vectors, start and goal tokens, positional encodings, then per token
    /// the activations, normed copy, q/k/v, attention output, feed-forward hidden and scores.
    pub const fn scratch_len(&self, len: usize) -> usize {
        let (d, n) = (self.d, len + 2);
        (2 * self.n_freq + self.d_time)
            + self.layers * d
            + 2 * d
            + len * d
            + n * d
            + n * d
            + 3 * n * d
            + n * d
            + n * self.d_ff
            + n
    }
}

/// Reads tensor records in order, checking each against the expected shape.
pub(crate) struct Cursor<'a> {
    body: &'a [u8],
    at: usize,
    format: u8,
    read: usize,
}

impl<'a> Cursor<'a> {
    pub(crate) fn new(h: &Header<'a>) -> Self {
        Self { body: h.body, at: 0, format: h.format, read: 0 }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], BlobError> {
        let end = self.at.checked_add(n).ok_or(BlobError::Truncated)?;
        let s = self.body.get(self.at..end).ok_or(BlobError::Truncated)?;
        self.at = end;
        Ok(s)
    }

    fn record(&mut self, rows: usize, cols: usize) -> Result<u8, BlobError> {
        let head = self.take(12)?;
        if head[1..4] != [0, 0, 0] {
            return Err(BlobError::Padding);
        }
        let r = u32::from_le_bytes([head[4], head[5], head[6], head[7]]) as usize;
        let c = u32::from_le_bytes([head[8], head[9], head[10], head[11]]) as usize;
        if r != rows || c != cols {
            return Err(BlobError::Shape);
        }
        self.read += 1;
        Ok(head[0])
    }

    /// An f32 vector of length `n`.
    pub(crate) fn vector(&mut self, n: usize) -> Result<F32s<'a>, BlobError> {
        if self.record(n, 1)? != KIND_VECTOR {
            return Err(BlobError::Kind);
        }
        Ok(F32s(self.take(4 * n)?))
    }

    /// A weight matrix `rows × cols` in the blob's weight format.
    pub(crate) fn matrix(&mut self, rows: usize, cols: usize) -> Result<Matrix<'a>, BlobError> {
        let kind = self.record(rows, cols)?;
        let n = rows.checked_mul(cols).ok_or(BlobError::Shape)?;
        let w = match (kind, self.format) {
            (KIND_F32_MATRIX, FORMAT_F32) => Weights::F32(self.take(n.checked_mul(4).ok_or(BlobError::Shape)?)?),
            (KIND_I8_MATRIX, FORMAT_INT8) => {
                let scales = self.take(4 * rows)?;
                let codes = self.take(n)?;
                let pad = (4 - n % 4) % 4;
                if self.take(pad)?.iter().any(|&b| b != 0) {
                    return Err(BlobError::Padding);
                }
                if (0..rows).any(|r| {
                    let s =
                        f32::from_le_bytes([scales[4 * r], scales[4 * r + 1], scales[4 * r + 2], scales[4 * r + 3]]);
                    !s.is_finite()
                }) {
                    return Err(BlobError::Scale);
                }
                Weights::I8 { scales, codes }
            }
            _ => return Err(BlobError::Kind),
        };
        Ok(Matrix { rows, cols, w })
    }

    /// A linear layer: matrix `rows × cols` then bias `rows`.
    pub(crate) fn linear(&mut self, rows: usize, cols: usize) -> Result<Linear<'a>, BlobError> {
        let w = self.matrix(rows, cols)?;
        let b = self.vector(rows)?;
        Ok(Linear { w, b })
    }

    /// Checks that every record was read and nothing trails.
    pub(crate) fn finish(self, expected: usize) -> Result<(), BlobError> {
        if self.read != expected {
            Err(BlobError::TensorCount)
        } else if self.at != self.body.len() {
            Err(BlobError::Trailing)
        } else {
            Ok(())
        }
    }
}

/// Number of tensors of an architecture (for the header's tensor count).
pub fn tensor_count(arch: u8, hp: &[u32]) -> Result<usize, BlobError> {
    let mut n = 0;
    tensor_specs(arch, hp, |_| n += 1)?;
    Ok(n)
}
