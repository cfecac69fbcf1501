//! Training of the CFM velocity fields, export to the shipped blob format, model checks.
//!
//! - [`config`]: the TOML config (`models/<name>.toml`) of a model and its training run.
//! - [`model`]: candle networks that mirror `flowmppi_core::field` tensor for tensor.
//! - [`trainer`]: conditional flow matching, AdamW, validation split, checkpoints, resume.
//! - [`export`]: checkpoint → `.fmb` blob (f32 and int8 with per-channel scales).
//! - [`check`]: unguided sampling quality on held-out windows (`flowmppi model-check`).
//! - [`synth`]: synthetic curved walks for development and tests.

pub mod check;
pub mod cli;
pub mod config;
pub mod export;
pub mod model;
pub mod synth;
pub mod testing;
pub mod trainer;
