//! Closed-loop evaluation: runner, metrics, CSV rows and the summary line.
//!
//! - [`scenario`]: which environment a scenario index builds (`sfm`, `sfm-noisy`, replays).
//! - [`runner`]: one closed-loop episode, and many in parallel.
//! - [`metrics`]: per-episode metrics and the summary line.
//! - [`csv`]: one CSV row per scenario.
//! - [`journal`]: rows written as scenarios finish, so an interrupted run resumes.
//! - [`paper`]: the paper's results (reference.md §9), to set beside ours.
//! - [`baseline`]: a straight-to-goal planner for sanity checks and tests.
//! - [`cli`]: `flowmppi eval`.

pub mod baseline;
pub mod cli;
pub mod csv;
pub mod journal;
pub mod metrics;
pub mod paper;
pub mod runner;
pub mod scenario;
