//! The evaluation does not depend on the thread count or on the batch a scenario ran in.
//!
//! Timing differs from run to run, so the CSVs compared here leave the timing columns out
//! (`write_rows(.., timing = false)`, the same as `flowmppi eval --no-timing`).
//! The planner is the real seeded MPPI with fewer samples (64 instead of 2,000) so that the
//! test runs in seconds; it keeps state between calls and draws random numbers, which is
//! what could leak between scenarios or threads.

use flowmppi_core::{
    HORIZON, Planner, RobotKind,
    planner::{MppiPlanner, MppiPlannerConfig},
};
use flowmppi_host::env::SfmParams;
use flowmppi_host::eval::csv::{RowLabels, write_rows};
use flowmppi_host::eval::runner::{EpisodeConfig, EvalSpec, run_scenarios};
use flowmppi_host::eval::scenario::EnvSource;
use flowmppi_host::planner_config::PlannerConfig;
use flowmppi_host::planners::HOST_MAX_HUMANS;

fn small_mppi(kind: RobotKind) -> impl Fn(u64) -> anyhow::Result<Box<dyn Planner + Send>> + Sync {
    move |seed| {
        let mut cfg = MppiPlannerConfig::reference(kind);
        cfg.mppi.samples = 64;
        Ok(Box::new(MppiPlanner::<HOST_MAX_HUMANS, HORIZON>::new(kind.model(), cfg, seed)) as Box<dyn Planner + Send>)
    }
}

fn csv(kind: RobotKind, noisy: bool, first: usize, count: usize, threads: usize) -> String {
    let env = if noisy {
        EnvSource::Sfm { name: "sfm-noisy", params: SfmParams::noisy() }
    } else {
        EnvSource::Sfm { name: "sfm", params: SfmParams::default() }
    };
    let spec = EvalSpec {
        env,
        robot: kind.model(),
        first,
        count,
        threads,
        episode: EpisodeConfig::default(),
        progress: false,
    };
    let eps = run_scenarios(&spec, &small_mppi(kind)).unwrap();
    let m: Vec<_> = eps.into_iter().map(|e| e.metrics).collect();
    let mut out = Vec::new();
    let config = PlannerConfig::reference().label().clone();
    let labels = RowLabels { env: spec.env.name(), dynamics: kind.name(), planner: "mppi", config: &config };
    write_rows(&mut out, labels, &m, false).unwrap();
    String::from_utf8(out).unwrap()
}

#[test]
fn one_thread_and_two_give_the_same_csv() {
    for (kind, noisy) in [(RobotKind::Unicycle, false), (RobotKind::DoubleIntegrator, true)] {
        let a = csv(kind, noisy, 0, 4, 1);
        let b = csv(kind, noisy, 0, 4, 2);
        assert_eq!(a, b, "{kind:?}");
        assert_eq!(a.lines().count(), 5);
        assert!(!a.contains("step_ms"), "timing columns are left out");
    }
}

#[test]
fn scenario_is_the_same_whatever_the_offset() {
    let kind = RobotKind::Unicycle;
    let all = csv(kind, true, 0, 5, 2);
    let tail = csv(kind, true, 3, 2, 1);
    let rows_all: Vec<&str> = all.lines().collect();
    let rows_tail: Vec<&str> = tail.lines().collect();
    assert_eq!(rows_all[0], rows_tail[0], "same header");
    assert_eq!(&rows_all[4..6], &rows_tail[1..3], "scenarios 3 and 4");
    assert!(rows_tail[1].starts_with("3,"));
    // And different scenarios really differ.
    assert_ne!(rows_all[1][2..], rows_all[2][2..]);
}
