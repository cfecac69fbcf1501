//! The desktop harness of flowmppi: datasets, crowd simulation, evaluation, training, plots.
//!
//! Layout follows the data flow: `data` (loaders, resampling, training windows, replay
//! suites) → `env` (social-force crowd, dataset replay) → `planners` (the core planners by
//! name) → `eval` (closed-loop runner, metrics, CSV) → `plot` (SVG figures); `train` fits
//! the CFM velocity fields that `models/` ships.

pub mod anatomy;
pub mod anytime;
pub mod bench;
pub mod data;
pub mod env;
pub mod eval;
pub mod firmware_scenario;
pub mod output;
pub mod planner_config;
pub mod planners;
pub mod plot;
pub mod report;
pub mod scratch;
pub mod sweep;
#[cfg(feature = "train")]
pub mod train;

/// The pedestrian data for tests that need it: `$FLOWMPPI_DATA` when set, else
/// `shared/data` next to the checkout (`host/../../shared/data`).
///
/// When it is absent the test is skipped with a message, except in CI (`CI` is `true` or
/// `1`, or `FLOWMPPI_REQUIRE_DATA=1`): there a missing data directory fails the test, so that
/// a runner without the data cannot pass while the data tests did nothing. `.ci/run` sets
/// `FLOWMPPI_REQUIRE_DATA=1` and `FLOWMPPI_DATA` to the data it found.
///
/// # Panics
/// In CI, when the data is missing.
pub fn test_data_dir() -> Option<std::path::PathBuf> {
    let d = match std::env::var_os("FLOWMPPI_DATA") {
        Some(p) => std::path::PathBuf::from(p),
        None => std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"),
    };
    if d.is_dir() {
        return Some(d);
    }
    let on = |k: &str| std::env::var(k).is_ok_and(|v| v == "1" || v.eq_ignore_ascii_case("true"));
    assert!(
        !(on("CI") || on("FLOWMPPI_REQUIRE_DATA")),
        "pedestrian data not found at {} and this is CI: set FLOWMPPI_DATA to the data directory \
         (laid out like shared/data, see its README)",
        d.display()
    );
    println!("SKIPPED: pedestrian data not found at {} (set FLOWMPPI_DATA, or check out shared/data)", d.display());
    None
}

/// The default location of the shared pedestrian datasets: `../shared/data` relative to the
/// working directory when it exists (the layout of a checkout next to `shared/`).
pub fn default_data_dir() -> Option<std::path::PathBuf> {
    let p = std::path::PathBuf::from("../shared/data");
    p.is_dir().then_some(p)
}
