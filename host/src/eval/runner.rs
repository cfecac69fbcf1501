//! The closed loop: environment → observation → planner → robot model → environment, and
//! the parallel run over many scenarios. [`run_episode`] is the one episode driver of the
//! host: `eval`, `sweep`, `anatomy`, `plot`, `bench` (its recordings) and `firmware-scenario`
//! all step episodes through it, so they share one fault policy.
//!
//! One step `k` (time `k·dt` → `(k+1)·dt`):
//! 1. `env.observe` gives the observed humans at time `k·dt` (possibly noisy);
//! 2. `planner.plan(Observation { robot, goal, humans })` is timed with [`Instant`]
//!    (the call only);
//! 3. its control is executed with the robot model's `step`. **Fault policy:** when `plan`
//!    returns an error, the robot brakes ([`RobotModel::brake`]: it stops at once when
//!    velocity-controlled, decelerates at its limit as a double integrator) and the step
//!    counts as a planner error; the planner is asked again at the next step;
//! 4. `env.step(&robot)` moves the humans to time `(k+1)·dt`, seeing the robot already there;
//! 5. robot and true humans, both at `(k+1)·dt`, go into the metrics.

use super::metrics::{COLLISION_RADIUS, DEFAULT_DEADLINE_MS, EpisodeMetrics, MetricsAccumulator};
use super::scenario::EnvSource;
use crate::env::Environment;
use anyhow::{Context, Result, ensure};
use flowmppi_core::{Human, Planner, Robot, RobotModel, RobotState, Vec2};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// What to record of an episode besides its metrics.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Record {
    /// Record the robot's and the humans' paths ([`Trajectory`]).
    pub trajectory: bool,
    /// Steps at which to keep the planned sequence (and the candidates, see
    /// [`CandidateHook`]) in [`Trajectory::snapshots`]. Needs `trajectory`.
    pub plan_steps: Vec<usize>,
}

/// Settings of one closed-loop episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeConfig {
    /// Planning deadline, ms: a slower `plan` call is a deadline miss (it still executes).
    pub deadline_ms: f64,
    /// Collision radius, m.
    pub collision_radius: f32,
    /// What to record.
    pub record: Record,
    /// Stop after this many steps (fewer than the environment's); `None` runs them all.
    pub max_steps: Option<usize>,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        Self {
            deadline_ms: DEFAULT_DEADLINE_MS,
            collision_radius: COLLISION_RADIUS,
            record: Record::default(),
            max_steps: None,
        }
    }
}

/// The plan at one step, as positions for plotting (world frame, m).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanSnapshot {
    /// The step `k` it was planned at (from the state at time `k·dt`).
    pub step: usize,
    /// The robot state it was planned from.
    pub state: RobotState,
    /// The chosen control sequence (robot units).
    pub controls: Vec<Vec2>,
    /// The chosen sequence rolled out through the robot model: robot centre at times
    /// `k·dt, (k+1)·dt, …` (first entry = the current position).
    pub path: Vec<Vec2>,
    /// The planner's candidate sequences at that step ([`Planner::candidates`], or what a
    /// [`CandidateHook`] gave), rolled out the same way.
    pub candidates: Vec<Candidate>,
}

/// One candidate sequence of a planning step, as a path.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The planner's group index (for the CFM planners the guidance block).
    pub group: usize,
    /// Robot centre at times `k·dt, (k+1)·dt, …`, m.
    pub path: Vec<Vec2>,
}

/// The paths of one episode, world frame, metres.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// The robot's goal.
    pub goal: Vec2,
    /// The robot's state at times `0, dt, …, T·dt` (`T + 1` entries).
    pub robot: Vec<RobotState>,
    /// The true humans at the same instants (`T + 1` entries; the set may change over time
    /// in a replay).
    pub humans: Vec<Vec<Human>>,
    /// What the planner observed at each step `k = 0..T` (`T` entries; noisy in
    /// `sfm-noisy`).
    pub observed: Vec<Vec<Human>>,
    /// The executed controls (`T` entries).
    pub controls: Vec<Vec2>,
    /// Planned sequences at the requested steps.
    pub snapshots: Vec<PlanSnapshot>,
}

/// The result of one episode.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    /// Its metrics.
    pub metrics: EpisodeMetrics,
    /// Its paths, when recorded.
    pub trajectory: Option<Trajectory>,
}

/// Called at each step of [`Record::plan_steps`] after `plan` returned (outside the timing),
/// with the step and the planner; returns `(group, control sequence)` pairs (robot units) that
/// the runner rolls out from the state planned from. Without a hook the runner asks
/// [`planner_candidates`].
pub type CandidateHook<'h> = &'h mut dyn FnMut(usize, &dyn Planner) -> Vec<(usize, Vec<Vec2>)>;

/// The candidates of the planner's last step through [`Planner::candidates`], copied.
pub fn planner_candidates(planner: &dyn Planner) -> Vec<(usize, Vec<Vec2>)> {
    let mut out = Vec::new();
    planner.candidates(&mut |group, seq| out.push((group, seq.to_vec())));
    out
}

fn rollout_path(robot: &Robot, start: &RobotState, controls: &[Vec2]) -> Vec<Vec2> {
    let mut states = vec![*start; controls.len()];
    // `states` is as long as `controls`, so the rollout cannot fail.
    let _ = robot.rollout(start, controls, &mut states);
    std::iter::once(start.pos).chain(states.iter().map(|s| s.pos)).collect()
}

/// Runs one closed-loop episode of `env` (at time 0) with `planner` (already reset).
pub fn run_episode(
    scenario: usize,
    env: &mut dyn Environment,
    robot: Robot,
    planner: &mut dyn Planner,
    cfg: &EpisodeConfig,
    mut candidates: Option<CandidateHook<'_>>,
) -> Episode {
    let goal = env.goal();
    let mut state = env.robot_start();
    let steps = cfg.max_steps.map_or(env.steps(), |m| m.min(env.steps()));
    let mut m = MetricsAccumulator::new(scenario, state.pos, cfg.collision_radius, cfg.deadline_ms);
    let mut traj = cfg.record.trajectory.then(|| Trajectory {
        goal,
        robot: vec![state],
        humans: vec![env.humans().to_vec()],
        ..Trajectory::default()
    });
    let mut observed: Vec<Human> = Vec::new();
    for k in 0..steps {
        env.observe(&mut observed);
        let obs = flowmppi_core::Observation { robot: state, goal, humans: &observed };
        let snapshot_here = traj.is_some() && cfg.record.plan_steps.contains(&k);
        let t0 = Instant::now();
        let result = planner.plan(&obs);
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        let (control, chosen) = match &result {
            Ok(p) => (p.control, snapshot_here.then(|| p.sequence.to_vec())),
            Err(_) => (robot.brake(&state), snapshot_here.then(Vec::new)),
        };
        m.record_plan(ms, result.is_err());
        let _ = result; // ends the borrow of the planner before the candidate hook
        if planner.last_step_intervened() {
            m.record_intervention();
        }
        if planner.last_step_cut() {
            m.record_cut();
        }
        if planner.last_step_restarted() {
            m.record_restart();
        }
        if planner.last_step_kept_plan() {
            m.record_kept_plan();
        }
        if planner.last_step_braking_plan() {
            m.record_braking_plan();
        }
        if planner.last_step_goal_plan() {
            m.record_goal_plan();
        }
        if planner.last_step_held_goal() {
            m.record_held_goal();
        }
        if let (Some(t), Some(controls)) = (traj.as_mut(), chosen) {
            let cands = match candidates.as_mut() {
                Some(h) => h(k, &*planner),
                None => planner_candidates(&*planner),
            };
            t.snapshots.push(PlanSnapshot {
                step: k,
                state,
                path: rollout_path(&robot, &state, &controls),
                candidates: cands
                    .iter()
                    .map(|(group, c)| Candidate { group: *group, path: rollout_path(&robot, &state, c) })
                    .collect(),
                controls,
            });
        }
        state = robot.step(&state, control);
        env.step(&state);
        m.record_instant(k + 1, state.pos, env.humans());
        m.record_goal_distance(k + 1, (state.pos - goal).norm());
        if let Some(t) = traj.as_mut() {
            t.robot.push(state);
            t.humans.push(env.humans().to_vec());
            t.observed.push(observed.clone());
            t.controls.push(control);
        }
    }
    Episode { metrics: m.finish(goal), trajectory: traj }
}

/// Stack of each worker thread, bytes (64 MiB). The CFM planners are built in place on the
/// heap (`CfmPlanner::new_in`), but unoptimised builds use far more stack than release ones,
/// so this leaves a wide margin. Only touched pages cost memory.
pub const WORKER_STACK_BYTES: usize = 64 << 20;

/// Makes the planner of one scenario from its seed (the scenario index).
pub type PlannerFactory<'f> = &'f (dyn Fn(u64) -> Result<Box<dyn Planner + Send>> + Sync);

/// A batch of scenarios to evaluate.
#[derive(Debug, Clone)]
pub struct EvalSpec {
    /// Where the environments come from.
    pub env: EnvSource,
    /// Robot model: the simulated robot's, which the planners must plan for
    /// ([`crate::planner_config::PlannerConfig::robot`]).
    pub robot: Robot,
    /// First scenario index.
    pub first: usize,
    /// Number of scenarios: indices `first..first + count`.
    pub count: usize,
    /// Worker threads (≥ 1).
    pub threads: usize,
    /// Per-episode settings.
    pub episode: EpisodeConfig,
    /// Show a progress bar on stderr when it is a terminal, else a line every tenth of the run.
    pub progress: bool,
}

/// Runs scenarios `first..first+count` in parallel. Each scenario builds its own environment
/// (seeded by its index) and its own planner (`factory(index)`), so the results do not depend
/// on the number of threads or on which batch a scenario ran in; they come back sorted by
/// index.
///
/// # Errors
/// Bad thread count, a scenario index past the end of a suite, or a failing factory.
pub fn run_scenarios(spec: &EvalSpec, factory: PlannerFactory<'_>) -> Result<Vec<Episode>> {
    run_scenarios_with(spec, factory, &RunControl::default())
}

/// Called with each finished episode, from the worker that ran it (e.g. to journal its row).
pub type FinishHook<'h> = &'h (dyn Fn(&Episode) -> Result<()> + Sync);

/// How [`run_scenarios_with`] is steered from outside.
#[derive(Default, Clone, Copy)]
pub struct RunControl<'c> {
    /// Scenarios not to run (already done, e.g. resumed from a journal).
    pub skip: Option<&'c std::collections::BTreeMap<usize, super::metrics::EpisodeMetrics>>,
    /// Called with each finished episode; an error stops the run and is returned.
    pub on_finish: Option<FinishHook<'c>>,
    /// When set (by Ctrl-C, see [`crate::output::interrupt`]), scenarios not yet started are
    /// not started; the ones running finish (and reach `on_finish`).
    pub stop: Option<&'c std::sync::atomic::AtomicBool>,
}

/// [`run_scenarios`], skipping `ctl.skip`, reporting each episode to `ctl.on_finish` as it
/// ends, and stopping early when `ctl.stop` is set. Returns the episodes it ran, sorted by
/// index (fewer than asked when stopped: the caller checks the flag).
///
/// # Errors
/// As [`run_scenarios`], or the hook's error.
pub fn run_scenarios_with(spec: &EvalSpec, factory: PlannerFactory<'_>, ctl: &RunControl<'_>) -> Result<Vec<Episode>> {
    ensure!(spec.threads >= 1, "need at least one thread");
    let end = spec.first.checked_add(spec.count).context("scenario range overflows")?;
    if let Some(n) = spec.env.scenario_count() {
        ensure!(end <= n, "scenarios {}..{end} asked but {} has {n}", spec.first, spec.env.name());
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(spec.threads)
        .stack_size(WORKER_STACK_BYTES)
        .build()
        .context("thread pool")?;
    let todo: Vec<usize> = (spec.first..end).filter(|i| ctl.skip.is_none_or(|s| !s.contains_key(i))).collect();
    let count = todo.len();
    let bar = if spec.progress { indicatif::ProgressBar::new(count as u64) } else { indicatif::ProgressBar::hidden() };
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} {elapsed_precise} eta {eta}")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_prefix(format!("{} {}", spec.env.name(), spec.robot.kind().name()));
    let robot = spec.robot;
    // Without a terminal the bar is hidden: log every tenth of the run instead.
    let log_plain = spec.progress && !std::io::stderr().is_terminal();
    let tenth = (count / 10).max(1);
    let finished = AtomicUsize::new(0);
    let stopped = || ctl.stop.is_some_and(|s| s.load(Ordering::SeqCst));
    let out: Result<Vec<Option<Episode>>> = pool.install(|| {
        todo.into_par_iter()
            .map(|i| {
                if stopped() {
                    return Ok(None);
                }
                let mut env = spec.env.build(i).with_context(|| format!("scenario {i}: environment"))?;
                let mut planner = factory(i as u64).with_context(|| format!("scenario {i}: planner"))?;
                let ep = run_episode(i, env.as_mut(), robot, planner.as_mut(), &spec.episode, None);
                if let Some(hook) = ctl.on_finish {
                    hook(&ep)?;
                }
                bar.inc(1);
                let done = finished.fetch_add(1, Ordering::Relaxed) + 1;
                if log_plain && (done.is_multiple_of(tenth) || done == count) {
                    eprintln!("{}: {done}/{count} scenarios", bar.prefix());
                }
                Ok(Some(ep))
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut out: Vec<Episode> = out?.into_iter().flatten().collect();
    out.sort_by_key(|e| e.metrics.scenario);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::baseline::StraightToGoal;
    use flowmppi_core::{Error, Observation, Plan, RobotKind};

    /// A scripted world: human `i` at `paths[i](t)` at instant `t·dt`, whatever the robot does.
    struct Scripted {
        at: fn(usize) -> Vec<Human>,
        t: usize,
        humans: Vec<Human>,
        steps: usize,
    }

    impl Scripted {
        fn new(at: fn(usize) -> Vec<Human>, steps: usize) -> Self {
            Self { at, t: 0, humans: at(0), steps }
        }
    }

    impl Environment for Scripted {
        fn robot_start(&self) -> RobotState {
            RobotState::AT_REST_ORIGIN
        }
        fn goal(&self) -> Vec2 {
            Vec2::new(2.0, 0.0)
        }
        fn steps(&self) -> usize {
            self.steps
        }
        fn humans(&self) -> &[Human] {
            &self.humans
        }
        fn step(&mut self, _robot: &RobotState) {
            self.t += 1;
            self.humans = (self.at)(self.t);
        }
    }

    fn no_humans(_t: usize) -> Vec<Human> {
        Vec::new()
    }

    /// Always `(1 m/s, 0)` forward for the single integrator, or an error on odd calls.
    struct Fixed {
        calls: usize,
        fail_odd: bool,
        seq: [Vec2; 1],
    }

    impl Planner for Fixed {
        fn plan(&mut self, _obs: &Observation<'_>) -> Result<Plan<'_>, Error> {
            self.calls += 1;
            if self.fail_odd && self.calls % 2 == 1 {
                return Err(Error::NonFiniteInput);
            }
            Ok(Plan { control: self.seq[0], sequence: &self.seq, cost: 0.0 })
        }
        fn reset(&mut self, _seed: u64) {}
        fn name(&self) -> &'static str {
            "fixed"
        }
        fn candidates(&self, visit: &mut dyn FnMut(usize, &[Vec2])) {
            visit(0, &[Vec2::new(0.0, 0.0)]);
            visit(3, &[Vec2::new(2.0, 0.0), Vec2::new(2.0, 0.0)]);
        }
    }

    #[test]
    fn collision_is_checked_at_the_same_instant() {
        // Robot (single integrator, 1 m/s along +x) at (0.1k, 0) at instant k; the human at
        // (0.1k, 1.6 − 0.4k). Same instant: distances 1.2, 0.8, 0.4 at k = 1, 2, 3 → first
        // collision at k = 3, minimum 0.4. Robot at k against humans at k − 1 would give
        // 0.806 at k = 3 (no collision); against humans at k + 1, 0.41 at k = 2 (collision one
        // step early) and 0.1 at k = 3.
        fn walker(t: usize) -> Vec<Human> {
            vec![Human::new(Vec2::new(0.1 * t as f32, 1.6 - 0.4 * t as f32), Vec2::new(1.0, -4.0))]
        }
        let mut env = Scripted::new(walker, 3);
        let robot = RobotKind::SingleIntegrator.model();
        let mut p = Fixed { calls: 0, fail_odd: false, seq: [Vec2::new(1.0, 0.0)] };
        let cfg = EpisodeConfig { record: Record { trajectory: true, plan_steps: vec![0] }, ..Default::default() };
        let e = run_episode(0, &mut env, robot, &mut p, &cfg, None);
        assert!(e.metrics.collision);
        assert_eq!(e.metrics.first_collision_step, Some(3));
        assert_eq!(e.metrics.collision_steps, 1);
        assert!((e.metrics.min_dist_m - 0.4).abs() < 1e-5, "{}", e.metrics.min_dist_m);
        let t = e.trajectory.unwrap();
        assert_eq!(t.robot.len(), 4);
        assert_eq!(t.humans.len(), 4);
        assert_eq!(t.snapshots.len(), 1);
        assert_eq!(t.snapshots[0].path.len(), 2);
        assert!((t.snapshots[0].path[1] - Vec2::new(0.1, 0.0)).norm() < 1e-6);
        let c = &t.snapshots[0].candidates;
        assert_eq!(c.iter().map(|c| (c.group, c.path.len())).collect::<Vec<_>>(), vec![(0, 2), (3, 3)]);
        assert!((c[1].path[2] - Vec2::new(0.4, 0.0)).norm() < 1e-6, "rolled out from the planned-from state");
    }

    #[test]
    fn time_zero_is_not_checked() {
        // A human 0.3 m from the start at t = 0 that leaps away: not a collision (the start is
        // given, not planned), and not the minimum distance.
        fn leaving(t: usize) -> Vec<Human> {
            vec![Human::new(Vec2::new(0.0, 0.3 + t as f32), Vec2::zeros())]
        }
        let mut env = Scripted::new(leaving, 2);
        let mut p = Fixed { calls: 0, fail_odd: false, seq: [Vec2::zeros()] };
        let e = run_episode(0, &mut env, RobotKind::SingleIntegrator.model(), &mut p, &EpisodeConfig::default(), None);
        assert!(!e.metrics.collision);
        assert!((e.metrics.min_dist_m - 1.3).abs() < 1e-6);
    }

    #[test]
    fn errors_stop_the_robot_and_are_counted() {
        let mut env = Scripted::new(no_humans, 4);
        let robot = RobotKind::SingleIntegrator.model();
        let mut p = Fixed { calls: 0, fail_odd: true, seq: [Vec2::new(1.0, 0.0)] };
        let e = run_episode(0, &mut env, robot, &mut p, &EpisodeConfig::default(), None);
        assert_eq!(e.metrics.planner_errors, 2);
        assert!((e.metrics.path_len_m - 0.2).abs() < 1e-6, "moved on 2 of 4 steps");
        assert_eq!(e.metrics.step_ms.len(), 4);
    }

    #[test]
    fn straight_planner_reaches_an_empty_goal() {
        for kind in [RobotKind::SingleIntegrator, RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
            let mut env = Scripted::new(no_humans, 80);
            let robot = kind.model();
            let mut p = StraightToGoal::new(robot, 1.0, 80);
            let e = run_episode(0, &mut env, robot, &mut p, &EpisodeConfig::default(), None);
            assert!(e.metrics.reach_m < 0.15, "{kind:?}: {}", e.metrics.reach_m);
        }
    }
}
