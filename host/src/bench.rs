//! `flowmppi bench`: wall-clock time of one planning step, on one core, per planner.
//!
//! The scene is scenario `--scenario` of the simulated crowd after `--at-step` steps, with the
//! robot part-way along the straight line to its goal (20 humans around it). The planner is
//! replayed through the steps before (so it holds a warm start and the horizon is 80 − step),
//! then one call is timed; this repeats `--iters` times.
//! The benchmark runs on the calling thread only; the core planners are single-threaded.

use crate::{
    env::{
        Environment,
        sfm::{SfmParams, SocialForceEnv},
    },
    eval::cli::Dynamics,
    eval::metrics::quantile,
    planners,
};
use anyhow::{Result, ensure};
use flowmppi_core::{Observation, RobotModel, RobotState, Vec2};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `flowmppi bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Planners to time, comma-separated.
    #[arg(long, default_value = "mppi,cfm,cfm-mppi,cfm-mppi-star", value_delimiter = ',')]
    pub planner: Vec<String>,
    /// Robot model.
    #[arg(long, value_enum, default_value = "unicycle")]
    pub dynamics: Dynamics,
    /// Model blob for the CFM planners (default: the shipped model).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Timed planning steps per planner.
    #[arg(long, default_value_t = 30)]
    pub iters: usize,
    /// Crowd scenario.
    #[arg(long, default_value_t = 0)]
    pub scenario: u64,
    /// Episode step at which the timed observation is taken (the warm-up plans the steps before).
    #[arg(long, default_value_t = 10)]
    pub at_step: usize,
}

/// One planner's timing.
#[derive(Debug, Clone)]
pub struct BenchResult {
    /// Planner name.
    pub planner: String,
    /// Timed steps.
    pub iters: usize,
    /// Median, 10th and 90th percentile, milliseconds.
    pub median_ms: f64,
    /// 10th percentile, ms.
    pub p10_ms: f64,
    /// 90th percentile, ms.
    pub p90_ms: f64,
}

/// Times `name` as [`BenchArgs`] says.
pub fn bench_planner(name: &str, a: &BenchArgs, model: Option<&'static [u8]>) -> Result<BenchResult> {
    ensure!(a.iters > 0, "--iters must be at least 1");
    let robot = a.dynamics.kind().model();
    let mut env = SocialForceEnv::new(SfmParams::default(), a.scenario)?;
    let goal = env.goal();
    let mut planner = planners::build_with_model(name, robot, a.scenario, model)?;
    let mut state = env.robot_start();
    let mut humans = Vec::new();
    // Record the warm-up episode once: the planner drives, the crowd reacts.
    let mut recorded: Vec<(RobotState, Vec<flowmppi_core::Human>)> = Vec::new();
    for _ in 0..a.at_step {
        env.observe(&mut humans);
        recorded.push((state, humans.clone()));
        let plan = planner.plan(&Observation { robot: state, goal, humans: &humans })?;
        state = robot.step(&state, plan.control);
        env.step(&state);
    }
    env.observe(&mut humans);
    recorded.push((state, humans.clone()));
    // Each timed call: a fresh episode replayed to `at_step` (warm start and horizon as in a
    // real run), then the one planning step that is timed.
    let mut times = Vec::with_capacity(a.iters);
    let mut sink = Vec2::zeros();
    for _ in 0..a.iters {
        planner.reset(a.scenario);
        for (s, h) in &recorded[..a.at_step] {
            sink += planner.plan(&Observation { robot: *s, goal, humans: h })?.control;
        }
        let (s, h) = &recorded[a.at_step];
        let obs = Observation { robot: *s, goal, humans: h };
        let t0 = Instant::now();
        let plan = planner.plan(&obs)?;
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        sink += plan.control;
    }
    std::hint::black_box(sink);
    times.sort_by(f64::total_cmp);
    Ok(BenchResult {
        planner: name.to_string(),
        iters: a.iters,
        median_ms: quantile(&times, 0.5),
        p10_ms: quantile(&times, 0.1),
        p90_ms: quantile(&times, 0.9),
    })
}

/// The widest x86 vector extension this binary was compiled for (`-C target-cpu` /
/// `target-feature`), which sets how wide the field and rollout loops run; results are the
/// same bits at every level (no fused multiply-add is ever emitted).
pub fn simd_level() -> &'static str {
    if cfg!(target_feature = "avx512f") {
        "avx512"
    } else if cfg!(target_feature = "avx2") {
        "avx2"
    } else if cfg!(target_feature = "avx") {
        "avx"
    } else if cfg!(target_feature = "sse2") {
        "sse2"
    } else if cfg!(target_feature = "neon") {
        "neon"
    } else {
        "scalar"
    }
}

/// Runs `flowmppi bench`.
pub fn run(a: BenchArgs) -> Result<()> {
    let model = if a.planner.iter().any(|p| planners::needs_model(p)) {
        Some(planners::load_model(a.model.as_deref())?)
    } else {
        None
    };
    for name in &a.planner {
        let r = bench_planner(name, &a, model)?;
        println!(
            "bench planner={} dynamics={} iters={} step_ms_median={:.3} step_ms_p10={:.3} step_ms_p90={:.3} simd={}",
            r.planner,
            a.dynamics.kind().name(),
            r.iters,
            r.median_ms,
            r.p10_ms,
            r.p90_ms,
            simd_level()
        );
    }
    Ok(())
}
