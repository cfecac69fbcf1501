//! The conditional flow-matching velocity field `v_θ(z, c, τ)`: allocation-free inference of
//! the trained models that `flowmppi train` / `flowmppi export` produce.
//!
//! ## Model space
//! Everything the network sees is divided by [`SCALE`] (10, as in the reference): `z ∈ R^{L×2}`
//! is the **scaled velocity sequence** (m/s ÷ 10), the goal is the scaled position at step
//! `L−1` (`dt·Σ z`, see [`goal_of`]), the start is the origin, and `τ ∈ [0, 1]` is flow time
//! (`τ = 0` noise, `τ = 1` data). Training regresses the conditional OT target `z1 − z0` at
//! `z_τ = τ z1 + (1−τ) z0`.
//!
//! ## Objectives
//! The same networks can be trained for three meanings of their output ([`Objective`], which
//! a blob declares): the flow velocity above (the shipped `mlp-h128`), the flow's end point
//! `z1` (`mlp-h128-endpoint`; the sampler turns it into `(ẑ1 − z)/(1 − τ)`), or a diffusion
//! model's clean sequence `x0` (`mlp-h128-ddpm`, sampled by DDIM; [`diffusion`]).
//!
//! ## Architectures
//! - [`Mlp`]: one fully connected network over the whole sequence, zero-padded to `max_len`.
//!   Input `[z_0.x, z_0.y, …, z_{L−1}.y, 0, …, 0, goal.x, goal.y]` (2·max_len + 2); every
//!   hidden layer `h_i = ReLU((W_i h_{i−1} + b_i + C_i e) ⊙ (1 + G_i e))` sees the
//!   conditioning features `e = [sin(π2^kτ), cos(π2^kτ)]_{k<n_freq} ++ [L / max_len]` through
//!   its own shift `C_i` and gain `G_i` (FiLM); the
//!   output layer gives 2·max_len values of which the first 2L are the velocity, plus a
//!   conditioned linear skip `(S e + s) ⊙ z` (each input coordinate times a coefficient that
//!   depends on τ and L): the bulk of the flow-matching target, `−z_τ/(1−τ)`-like, is a
//!   per-coordinate linear map of the input that a hidden layer narrower than 2L cannot carry,
//!   so the skip carries it and the hidden layers model the trajectory. Because the
//!   padded inputs are zero and `τ`, `L` and the goal are shared by a whole batch, inference
//!   computes `b_i + C_i e`, `1 + G_i e` (and the goal's share of layer 0) once per batch and only the
//!   first 2L columns of `W_0` and rows of the output layer per sample: cost per sample at
//!   L = 80 is `hidden·160 + (layers−1)·hidden² + 160·hidden + layers·hidden + 160`
//!   multiply-adds.
//! - [`Transformer`]: tokens `[start, u_0 … u_{L−1}, goal]`, each a Linear(2→d) (one per token
//!   type), sinusoidal positional encoding on the trajectory tokens, a flow-time embedding
//!   (sinusoidal → Linear → SiLU → Linear) added through a per-layer Linear(d→d) to every token
//!   before each layer, pre-norm encoder layers (full bidirectional multi-head attention, ReLU
//!   feed-forward), a final LayerNorm and a Linear(d→2) on the trajectory tokens.
//!
//! Both read their weights in place from a blob ([`blob`] documents the byte layout), as
//! `f32` or as `int8` with one `f32` scale per output channel. The MLP's `int8` layers
//! quantize each layer input to `i16` and sum exactly in `i32` (`intdot`: `SMLAD` on a
//! Cortex-M7, two multiply-adds per instruction); the transformer's convert its weights to
//! `f32` (its activations stay `f32`).
//!
//! ## Numerics
//! `libm` for every transcendental function and fixed summation orders without fused
//! multiply-add, so the host and a Cortex-M give the same bits.

pub mod blob;
pub mod diffusion;
mod intdot;
mod mlp;
pub mod quant;
mod transformer;

pub use blob::{MlpHparams, TensorSpec, TransformerHparams};
pub use diffusion::{DdimStep, DiffusionSchedule, Objective};
pub use mlp::Mlp;
pub use transformer::Transformer;

use crate::{BlobError, Error, Vec2};

/// Divisor from metres and m/s to model units (reference: 10).
pub const SCALE: f32 = 10.0;

/// The reference cold-start flow-time schedule (9 Euler steps from noise to data).
pub const COLD_SCHEDULE: [f32; 10] = [0.0, 0.5, 0.8, 0.85, 0.9, 0.92, 0.94, 0.96, 0.98, 1.0];

/// Most layers a blob may declare (hidden layers of the MLP, encoder layers of the transformer).
pub const MAX_LAYERS: usize = 8;

/// A conditional flow-matching velocity field over scaled velocity sequences.
///
/// Designed for the guided sampler: one call evaluates a whole batch of `B` sequences of the
/// same length `len` at the same flow time and goal (what Algorithm 1 does at each step), so
/// the conditioning work is done once per call. `z` and `out` hold `B·len` vectors, sample
/// after sample (`z[b·len + t]` is step `t` of sample `b`). `scratch` is caller-owned working
/// memory of at least [`scratch_len(len)`](VelocityField::scratch_len) floats, independent of
/// `B`. Nothing allocates and nothing panics on bad arguments.
pub trait VelocityField {
    /// Longest sequence the model accepts.
    fn max_len(&self) -> usize;

    /// What the output means ([`Objective::Flow`] unless the model says otherwise): the
    /// guided sampler integrates a flow field and denoises a diffusion model, and refuses a
    /// model whose objective is not the one its configuration asks for.
    fn objective(&self) -> Objective {
        Objective::Flow
    }

    /// `f32`s of scratch one call with sequences of length `len` needs (any batch size).
    fn scratch_len(&self, len: usize) -> usize;

    /// Evaluates `out = v_θ(z, goal, τ)` for a batch of `z.len() / len` sequences.
    ///
    /// `goal` is the scaled goal (position at step `len − 1` relative to the start, ÷ 10),
    /// `tau` the flow time. Errors: [`Error::EmptySequence`] for `len == 0`,
    /// [`Error::SequenceTooLong`] for `len > max_len()`, [`Error::BufferTooSmall`] when `z.len()`
    /// is not a multiple of `len`, `out.len() != z.len()` or scratch is short,
    /// [`Error::NonFiniteInput`] for a non-finite goal or `tau`. (Non-finite entries of `z` are
    /// not checked; they give non-finite outputs.)
    fn eval_batch(
        &self,
        z: &[Vec2],
        len: usize,
        goal: Vec2,
        tau: f32,
        out: &mut [Vec2],
        scratch: &mut [f32],
    ) -> Result<(), Error>;

    /// One sequence: `eval_batch` with `len = z.len()`.
    fn eval(&self, z: &[Vec2], goal: Vec2, tau: f32, out: &mut [Vec2], scratch: &mut [f32]) -> Result<(), Error> {
        self.eval_batch(z, z.len(), goal, tau, out, scratch)
    }
}

/// Caller-owned scratch of `N` floats (e.g. a field of the planner's state struct).
#[derive(Debug, Clone)]
pub struct Scratch<const N: usize> {
    /// The working memory.
    pub buf: [f32; N],
}

impl<const N: usize> Scratch<N> {
    /// Zeroed scratch.
    pub const fn new() -> Self {
        Self { buf: [0.0; N] }
    }
}

impl<const N: usize> Default for Scratch<N> {
    fn default() -> Self {
        Self::new()
    }
}

/// Turns an end-point flow field's output ([`Objective::FlowEndpoint`]) into the velocity at
/// flow time `tau`: `out ← (out − z)·(1/(1 − τ))`, entry by entry. `tau` must be below 1 (a
/// schedule evaluates the field only before its last time, 1).
pub fn endpoint_to_velocity(z: &[Vec2], out: &mut [Vec2], tau: f32) {
    let k = 1.0 / (1.0 - tau);
    for (o, x) in out.iter_mut().zip(z) {
        *o = (*o - *x) * k;
    }
}

/// The scaled goal of a scaled velocity sequence: its end point `dt·Σ z` (summed in order).
pub fn goal_of(z: &[Vec2]) -> Vec2 {
    let mut p = Vec2::zeros();
    for v in z {
        p += v * crate::DT;
    }
    p
}

/// Flow-time features: `out[2k] = sin(π·2^k·τ)`, `out[2k+1] = cos(π·2^k·τ)` for `k < out.len()/2`.
///
/// Shared by training (host) and inference, so both see the same bits.
pub fn time_features(tau: f32, out: &mut [f32]) {
    for (k, pair) in out.chunks_exact_mut(2).enumerate() {
        let a = (core::f32::consts::PI * (1u32 << k.min(31)) as f32) * tau;
        pair[0] = libm::sinf(a);
        pair[1] = libm::cosf(a);
    }
}

/// Sinusoidal positional encoding of position `pos` over `out.len()` (even) channels:
/// `out[2i] = sin(pos·ω_i)`, `out[2i+1] = cos(pos·ω_i)`, `ω_i = exp(−ln(10000)·2i/d)`.
pub fn positional_encoding(pos: usize, out: &mut [f32]) {
    let d = out.len() as f32;
    for (i, pair) in out.chunks_exact_mut(2).enumerate() {
        let w = libm::expf(-9.210_340_4 * (2 * i) as f32 / d);
        let a = pos as f32 * w;
        pair[0] = libm::sinf(a);
        pair[1] = libm::cosf(a);
    }
}

/// Common argument checks of [`VelocityField::eval_batch`], with the errors its contract
/// lists; `scratch` is the scratch length given and `need` what the field needs. Returns the
/// batch size. Public so that every implementor, in this crate or not, checks alike.
#[allow(clippy::too_many_arguments)]
pub fn check_args(
    z: &[Vec2],
    len: usize,
    max_len: usize,
    goal: Vec2,
    tau: f32,
    out: &[Vec2],
    scratch: usize,
    need: usize,
) -> Result<usize, Error> {
    if len == 0 {
        return Err(Error::EmptySequence);
    }
    if len > max_len {
        return Err(Error::SequenceTooLong);
    }
    if !z.len().is_multiple_of(len) || out.len() != z.len() || scratch < need {
        return Err(Error::BufferTooSmall);
    }
    if !tau.is_finite() || !goal.x.is_finite() || !goal.y.is_finite() {
        return Err(Error::NonFiniteInput);
    }
    Ok(z.len() / len)
}

/// A velocity field loaded from a blob: either architecture, `f32` or `int8` weights.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum Field<'a> {
    /// The MLP.
    Mlp(Mlp<'a>),
    /// The transformer.
    Transformer(Transformer<'a>),
}

impl<'a> Field<'a> {
    /// Parses and checks a blob (magic, version, length, checksum, every shape). A corrupt,
    /// truncated or mismatched blob gives the [`BlobError`] that says what failed (it converts
    /// into [`Error::InvalidModel`] with `?`).
    pub fn from_blob(bytes: &'a [u8]) -> Result<Self, BlobError> {
        let h = blob::parse_header(bytes)?;
        match h.arch {
            blob::ARCH_MLP => Ok(Field::Mlp(Mlp::from_header(&h)?)),
            blob::ARCH_TRANSFORMER => Ok(Field::Transformer(Transformer::from_header(&h)?)),
            _ => Err(BlobError::Architecture),
        }
    }

    /// `true` when the matrices are `int8`.
    pub fn is_int8(&self) -> bool {
        match self {
            Field::Mlp(m) => m.is_int8(),
            Field::Transformer(t) => t.is_int8(),
        }
    }

    /// Number of parameters (weights, biases, norm parameters).
    pub fn param_count(&self) -> usize {
        match self {
            Field::Mlp(m) => m.param_count(),
            Field::Transformer(t) => t.param_count(),
        }
    }

    /// Multiply-adds of one evaluation of one sequence of length `len` (excluding the
    /// once-per-batch conditioning work).
    pub fn macs(&self, len: usize) -> usize {
        match self {
            Field::Mlp(m) => m.macs(len),
            Field::Transformer(t) => t.macs(len),
        }
    }
}

impl VelocityField for Field<'_> {
    fn objective(&self) -> Objective {
        match self {
            Field::Mlp(m) => m.objective(),
            Field::Transformer(_) => Objective::Flow,
        }
    }
    fn max_len(&self) -> usize {
        match self {
            Field::Mlp(m) => m.max_len(),
            Field::Transformer(t) => t.max_len(),
        }
    }
    fn scratch_len(&self, len: usize) -> usize {
        match self {
            Field::Mlp(m) => m.scratch_len(len),
            Field::Transformer(t) => t.scratch_len(len),
        }
    }
    fn eval_batch(
        &self,
        z: &[Vec2],
        len: usize,
        goal: Vec2,
        tau: f32,
        out: &mut [Vec2],
        scratch: &mut [f32],
    ) -> Result<(), Error> {
        match self {
            Field::Mlp(m) => m.eval_batch(z, len, goal, tau, out, scratch),
            Field::Transformer(t) => t.eval_batch(z, len, goal, tau, out, scratch),
        }
    }
}
