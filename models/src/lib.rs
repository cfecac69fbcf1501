//! Trained CFM velocity-field weights shipped with flowmppi.
//!
//! Each model is a byte blob in the format that `flowmppi export` writes and that
//! `flowmppi_core` loads; the model cards next to the blobs say how each was made.
#![no_std]
