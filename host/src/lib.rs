//! The desktop harness of flowmppi: datasets, crowd simulation, evaluation, training, plots.
//!
//! Layout follows the data flow: `data` (loaders, resampling, training windows, replay
//! suites) → `env` (social-force crowd, dataset replay) → `planners` (the core planners by
//! name) → `eval` (closed-loop runner, metrics, CSV) → `plot` (SVG figures); `train` fits
//! the CFM velocity fields that `models/` ships.

pub mod anatomy;
pub mod bench;
pub mod data;
pub mod env;
pub mod eval;
pub mod firmware_scenario;
pub mod output;
pub mod planner_config;
pub mod planners;
pub mod plot;
pub mod sweep;
pub mod train;

/// The default location of the shared pedestrian datasets: `../shared/data` relative to the
/// working directory when it exists (the layout of a checkout next to `shared/`).
pub fn default_data_dir() -> Option<std::path::PathBuf> {
    let p = std::path::PathBuf::from("../shared/data");
    p.is_dir().then_some(p)
}
