//! Closed-loop evaluation: runner, metrics, CSV rows and the summary line.

pub mod cli;
