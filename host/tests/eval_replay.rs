//! The runner on a dataset replay: a suite built from a real UCY file (skipped when the
//! shared data is not there), scenario `i` of the suite is the same whatever the batch.

use flowmppi_core::{HORIZON, Planner, RobotKind};
use flowmppi_host::data::suite;
use flowmppi_host::eval::baseline::StraightToGoal;
use flowmppi_host::eval::runner::{EpisodeConfig, EvalSpec, run_scenarios};
use flowmppi_host::eval::scenario::EnvSource;
use std::path::PathBuf;
use std::sync::Arc;

fn zara01() -> Option<PathBuf> {
    let p = flowmppi_host::test_data_dir()?.join("ucy/sgan/all_data/crowds_zara01.txt");
    assert!(p.is_file(), "the data directory has no {}", p.display());
    Some(p)
}

#[test]
fn replay_runs_and_is_batch_independent() {
    let Some(f) = zara01() else { return };
    let s = suite::build_suite_from_sgan_file(&f, suite::SUITE_SIZE, &suite::SuiteRule::default()).unwrap();
    assert!(s.len() >= 6);
    let env = EnvSource::Replay { name: "replay", suite: Arc::new(s), velocity_window: 1 };
    let kind = RobotKind::Unicycle;
    let factory = move |_seed: u64| -> anyhow::Result<Box<dyn Planner + Send>> {
        Ok(Box::new(StraightToGoal::new(kind.model(), 1.2, HORIZON)))
    };
    let spec = |first, count, threads| EvalSpec {
        env: env.clone(),
        robot: kind.model(),
        first,
        count,
        threads,
        episode: EpisodeConfig::default(),
        progress: false,
    };
    let strip = |v: Vec<flowmppi_host::eval::runner::Episode>| {
        v.into_iter()
            .map(|e| {
                let m = e.metrics;
                (m.scenario, m.collision, m.first_collision_step, m.reach_m, m.min_dist_m, m.path_len_m)
            })
            .collect::<Vec<_>>()
    };
    let all = strip(run_scenarios(&spec(0, 6, 2), &factory).unwrap());
    let tail = strip(run_scenarios(&spec(4, 2, 1), &factory).unwrap());
    assert_eq!(&all[4..], &tail[..]);
    assert!(all.iter().all(|r| r.4.is_finite()), "every replay scenario has humans");
    // Past the end of the suite: an error, not a panic.
    let n = env.scenario_count().unwrap();
    assert!(run_scenarios(&spec(n - 1, 2, 1), &factory).is_err());
}
