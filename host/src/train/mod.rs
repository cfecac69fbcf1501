//! Training of the CFM velocity fields, export to the shipped blob format, model checks.
//!
//! - [`config`]: the TOML config (`models/<name>.toml`) of a model and its training run.
//! - [`model`]: candle networks that mirror `flowmppi_core::prior` tensor for tensor.
//! - [`trainer`]: the conditional flow-matching loop, validation, resume; with [`split`] (the
//!   validation split), [`optim`] (AdamW, the schedule), [`ema`] (a moving average of the
//!   weights) and [`checkpoint`] (atomic checkpoints).
//! - [`export`]: checkpoint → `.fmb` blob (f32 and int8 with per-channel scales).
//! - [`check`]: unguided sampling quality on held-out windows (`flowmppi model-check`).
//! - [`synth`]: synthetic curved walks for development and tests.

pub mod check;
pub mod checkpoint;
pub mod cli;
pub mod config;
pub mod ema;
pub mod export;
pub mod model;
pub mod optim;
pub mod split;
pub mod synth;
pub mod testing;
pub mod trainer;
