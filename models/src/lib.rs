//! Trained CFM velocity-field weights shipped with flowmppi.
//!
//! Each model is a byte blob in the format that `flowmppi export` writes and that
//! `flowmppi_core::field::Field::from_blob` loads (layout: `flowmppi_core::field::blob`);
//! the model cards next to the blobs (`models/<name>.md`) say how each was made.
#![no_std]

/// Every shipped model: (name, int8 blob, f32 blob).
pub static ALL: &[(&str, &[u8], &[u8])] = &[];
