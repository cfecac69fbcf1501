//! SVG figures.

pub mod cli;
