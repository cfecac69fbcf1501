//! `flowmppi bench`: wall-clock time of one planning step, on one core, per planner.
//!
//! The scene is scenario `--scenario` of the simulated crowd after `--at-step` steps, with the
//! robot part-way along the straight line to its goal (20 humans around it). The planner is
//! replayed through the steps before (so it holds a warm start and the horizon is 80 − step),
//! then one call is timed; this repeats `--iters` times.
//!
//! With `--episode`, every step of the whole episode is timed instead (the horizon shrinks
//! from 80 to 1, as in the paper's protocol): the episode is recorded once, then replayed
//! `--iters` times, and each step's time is the median over the replays. The summary gives
//! the median, 90th and 99th percentile and maximum over the steps, and the first (full-horizon,
//! cold-start) step.
//!
//! The benchmark runs on the calling thread only; the core planners are single-threaded.

use crate::{
    env::{
        Environment,
        sfm::{SfmParams, SocialForceEnv},
    },
    eval::cli::Dynamics,
    eval::metrics::quantile,
    eval::runner::{EpisodeConfig, Record, run_episode},
    planner_config::{PlannerConfig, PlannerConfigArgs},
    planners,
    plot::step_times::{Series, render_step_times},
};
use anyhow::{Context, Result, ensure};
use flowmppi_core::{Observation, Robot, RobotState, Vec2};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `flowmppi bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Planners to time, comma-separated.
    #[arg(long, default_value = "mppi,cfm,cfm-mppi,cfm-mppi-star,diff-mppi,diff-mppi-star", value_delimiter = ',')]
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
    /// Time every step of the whole episode (horizon 80 down to 1) instead of one step.
    #[arg(long)]
    pub episode: bool,
    /// With `--episode`: per-step times as CSV (`planner,dynamics,step,horizon,ms_median,ms_p10`).
    #[arg(long, requires = "episode")]
    pub out: Option<PathBuf>,
    /// With `--episode`: the per-step times as an SVG chart, one line per planner.
    #[arg(long, requires = "episode")]
    pub svg: Option<PathBuf>,
    #[command(flatten)]
    pub config: PlannerConfigArgs,
}

/// One planner's timing.
#[derive(Debug, Clone)]
pub struct BenchResult {
    /// Planner name.
    pub planner: String,
    /// Timed steps.
    pub iters: usize,
    /// Median step time, milliseconds.
    pub median_ms: f64,
    /// 10th percentile, ms.
    pub p10_ms: f64,
    /// 90th percentile, ms.
    pub p90_ms: f64,
    /// 99th percentile, ms (with fewer than 100 timed steps, interpolated toward the slowest).
    pub p99_ms: f64,
    /// The prior's work in the timed step (the same in every replay): network evaluations
    /// and reward-gradient evaluations ([`flowmppi_core::planner::PriorWork`]).
    pub work: flowmppi_core::planner::PriorWork,
}

/// The steps of one closed-loop episode: what the planner observed at each step.
type Recording = Vec<(RobotState, Vec<flowmppi_core::Human>)>;

/// Records the first `steps` steps of scenario `scenario` (the planner drives, the crowd
/// reacts): what the planner observed at each, at most the episode's length.
fn record(
    planner: &mut dyn flowmppi_core::Planner,
    robot: &Robot,
    env: &mut SocialForceEnv,
    steps: usize,
) -> Result<Recording> {
    let cfg = EpisodeConfig {
        record: Record { trajectory: true, plan_steps: Vec::new() },
        max_steps: Some(steps),
        ..EpisodeConfig::default()
    };
    let ep = run_episode(0, env, *robot, planner, &cfg, None);
    ensure!(ep.metrics.planner_errors == 0, "the planner failed {} times while recording", ep.metrics.planner_errors);
    let t = ep.trajectory.context("the episode driver recorded no trajectory")?;
    Ok(t.robot.into_iter().zip(t.observed).collect())
}

/// The planner `name` on scenario `a.scenario`, with the goal and the first `steps` steps of
/// the episode it drives there (see [`record`]).
fn setup(
    name: &str,
    a: &BenchArgs,
    model: Option<&'static [u8]>,
    config: &PlannerConfig,
    steps: usize,
) -> Result<(Box<dyn flowmppi_core::Planner + Send>, Vec2, Recording)> {
    ensure!(a.iters > 0, "--iters must be at least 1");
    let robot = config.robot(name, a.dynamics.kind())?;
    let mut env = SocialForceEnv::new(SfmParams::default(), a.scenario)?;
    let goal = env.goal();
    let mut planner = planners::build_with(name, robot, a.scenario, model, config)?;
    let recorded = record(planner.as_mut(), &robot, &mut env, steps)?;
    Ok((planner, goal, recorded))
}

/// One timed planning call: milliseconds, the control (to keep the call from being
/// optimised away) and the length of the planned sequence (the horizon).
fn timed_plan(planner: &mut dyn flowmppi_core::Planner, obs: &Observation<'_>) -> Result<(f64, Vec2, usize)> {
    let t0 = Instant::now();
    let plan = planner.plan(obs)?;
    Ok((t0.elapsed().as_secs_f64() * 1e3, plan.control, plan.sequence.len()))
}

/// Times `name` as [`BenchArgs`] says.
pub fn bench_planner(
    name: &str,
    a: &BenchArgs,
    model: Option<&'static [u8]>,
    config: &PlannerConfig,
) -> Result<BenchResult> {
    // Record the warm-up episode once.
    let (mut planner, goal, recorded) = setup(name, a, model, config, a.at_step.saturating_add(1))?;
    ensure!(
        recorded.len() == a.at_step + 1,
        "--at-step {} is past the last step ({}) of the episode",
        a.at_step,
        recorded.len().saturating_sub(1)
    );
    // Each timed call: a fresh episode replayed to `at_step` (warm start and horizon as in a
    // real run), then the one planning step that is timed.
    let mut times = Vec::with_capacity(a.iters);
    let mut sink = Vec2::zeros();
    let mut work = flowmppi_core::planner::PriorWork::NONE;
    for _ in 0..a.iters {
        planner.reset(a.scenario);
        for (s, h) in &recorded[..a.at_step] {
            sink += planner.plan(&Observation { robot: *s, goal, humans: h })?.control;
        }
        let (s, h) = &recorded[a.at_step];
        let (ms, control, _) = timed_plan(planner.as_mut(), &Observation { robot: *s, goal, humans: h })?;
        times.push(ms);
        sink += control;
        work = planner.prior_work();
    }
    std::hint::black_box(sink);
    times.sort_by(f64::total_cmp);
    Ok(BenchResult {
        planner: name.to_string(),
        iters: a.iters,
        median_ms: quantile(&times, 0.5),
        p10_ms: quantile(&times, 0.1),
        p90_ms: quantile(&times, 0.9),
        p99_ms: quantile(&times, 0.99),
        work,
    })
}

/// One planner's per-step times over a whole episode (`--episode`).
#[derive(Debug, Clone)]
pub struct EpisodeBench {
    /// Planner name.
    pub planner: String,
    /// Replays of the episode.
    pub rounds: usize,
    /// Per step `t`: `(horizon the plan covered, median ms over the replays, 10th percentile ms)`.
    pub steps: Vec<(usize, f64, f64)>,
}

impl EpisodeBench {
    /// Quantile `q` over the steps of the per-step medians, ms.
    pub fn quantile_ms(&self, q: f64) -> f64 {
        let mut m: Vec<f64> = self.steps.iter().map(|s| s.1).collect();
        m.sort_by(f64::total_cmp);
        quantile(&m, q)
    }
}

/// Times every step of scenario `--scenario`'s episode, `--iters` replays (see the module docs).
pub fn bench_episode(
    name: &str,
    a: &BenchArgs,
    model: Option<&'static [u8]>,
    config: &PlannerConfig,
) -> Result<EpisodeBench> {
    let (mut planner, goal, recorded) = setup(name, a, model, config, usize::MAX)?;
    let steps = recorded.len();
    let mut times = vec![Vec::with_capacity(a.iters); steps];
    // The horizon each step planned over (the same in every replay).
    let mut horizons = vec![0; steps];
    let mut sink = Vec2::zeros();
    for _ in 0..a.iters {
        planner.reset(a.scenario);
        for (((s, h), t), hz) in recorded[..steps].iter().zip(times.iter_mut()).zip(horizons.iter_mut()) {
            let (ms, control, len) = timed_plan(planner.as_mut(), &Observation { robot: *s, goal, humans: h })?;
            t.push(ms);
            *hz = len;
            sink += control;
        }
    }
    std::hint::black_box(sink);
    let steps = times
        .iter_mut()
        .zip(horizons)
        .map(|(t, hz)| {
            t.sort_by(f64::total_cmp);
            (hz, quantile(t, 0.5), quantile(t, 0.1))
        })
        .collect();
    Ok(EpisodeBench { planner: name.to_string(), rounds: a.iters, steps })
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
        planners::model_arg(a.model.as_deref())?
    } else {
        None
    };
    // Loaded once, so a bad file fails before any timing; its label ends every line.
    let config = a.config.load()?;
    let label = config.label();
    for p in a.out.iter().chain(a.svg.iter()) {
        crate::output::check_writable(p)?;
    }
    if a.episode {
        return run_episode_bench(&a, model, &config);
    }
    for name in &a.planner {
        let r = bench_planner(name, &a, model, &config)?;
        println!(
            "bench planner={} dynamics={} iters={} step_ms_median={:.3} step_ms_p10={:.3} step_ms_p90={:.3} step_ms_p99={:.3} \
             net_evals={} guided_evals={} simd={} {label}",
            r.planner,
            a.dynamics.kind().name(),
            r.iters,
            r.median_ms,
            r.p10_ms,
            r.p90_ms,
            r.p99_ms,
            r.work.evaluations,
            r.work.guided,
            simd_level()
        );
    }
    Ok(())
}

/// `flowmppi bench --episode`: one summary line per planner, and the per-step CSV.
fn run_episode_bench(a: &BenchArgs, model: Option<&'static [u8]>, config: &PlannerConfig) -> Result<()> {
    let label = config.label();
    let mut csv = match &a.out {
        Some(p) => {
            let mut w = csv::Writer::from_path(p).with_context(|| format!("cannot create {}", p.display()))?;
            w.write_record(["planner", "dynamics", "step", "horizon", "ms_median", "ms_p10"])?;
            Some(w)
        }
        None => None,
    };
    let mut series = Vec::new();
    for name in &a.planner {
        let r = bench_episode(name, a, model, config)?;
        series.push(Series { label: name.clone(), ms: r.steps.iter().map(|s| s.1).collect() });
        let first = r.steps.first().map_or(f64::NAN, |s| s.1);
        println!(
            "bench-episode planner={} dynamics={} steps={} rounds={} step_ms_median={:.3} step_ms_p90={:.3} step_ms_p99={:.3} \
             step_ms_max={:.3} first_step_ms={:.3} simd={} {label}",
            r.planner,
            a.dynamics.kind().name(),
            r.steps.len(),
            r.rounds,
            r.quantile_ms(0.5),
            r.quantile_ms(0.9),
            r.quantile_ms(0.99),
            r.quantile_ms(1.0),
            first,
            simd_level()
        );
        if let Some(w) = csv.as_mut() {
            let dynamics = a.dynamics.kind().name();
            for (k, (h, med, p10)) in r.steps.iter().enumerate() {
                w.write_record([
                    name.as_str(),
                    dynamics,
                    &k.to_string(),
                    &h.to_string(),
                    &format!("{med:.4}"),
                    &format!("{p10:.4}"),
                ])?;
            }
        }
    }
    if let Some(mut w) = csv {
        w.flush()?;
    }
    if let Some(p) = &a.svg {
        let title = format!(
            "one planning step on one core, scenario {}, {} ({}, median of {} replays)",
            a.scenario,
            a.dynamics.kind().name(),
            simd_level(),
            a.iters
        );
        crate::output::write_atomic(p, render_step_times(&title, &series, Some(10.0)).as_bytes())?;
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(episode: bool) -> BenchArgs {
        BenchArgs {
            planner: vec!["mppi".into()],
            dynamics: Dynamics::DoubleIntegrator,
            model: None,
            iters: 2,
            scenario: 3,
            at_step: 10,
            episode,
            out: None,
            svg: None,
            config: PlannerConfigArgs::default(),
        }
    }

    /// `--episode` times each of the episode's steps, with the horizon the planner sees there.
    #[test]
    fn episode_times_every_step_with_its_horizon() {
        let r = bench_episode("mppi", &args(true), None, &PlannerConfig::builtin()).unwrap();
        assert_eq!(r.rounds, 2);
        assert_eq!(r.steps.len(), SfmParams::default().steps);
        for (k, &(h, med, p10)) in r.steps.iter().enumerate() {
            assert_eq!(h, flowmppi_core::HORIZON - k);
            assert!(med.is_finite() && p10.is_finite() && 0.0 <= p10 && p10 <= med, "step {k}: {p10} {med}");
        }
        assert!(r.quantile_ms(0.5) <= r.quantile_ms(0.9) && r.quantile_ms(0.9) <= r.quantile_ms(1.0));
        let one = bench_planner("mppi", &args(false), None, &PlannerConfig::builtin()).unwrap();
        assert!(one.p10_ms <= one.median_ms && one.median_ms <= one.p90_ms && one.p90_ms <= one.p99_ms);
        let mut zero = args(true);
        zero.iters = 0;
        assert!(bench_episode("mppi", &zero, None, &PlannerConfig::builtin()).is_err());
        let mut late = args(false);
        late.at_step = 80;
        let e = bench_planner("mppi", &late, None, &PlannerConfig::builtin()).unwrap_err().to_string();
        assert!(e.contains("past the last step (79)"), "{e}");
        late.at_step = 79;
        assert!(bench_planner("mppi", &late, None, &PlannerConfig::builtin()).is_ok(), "the last step is timed");
    }
}
