//! Per-episode metrics and the summary over many episodes.
//!
//! Conventions (world frame, metres, milliseconds):
//! - Robot and humans are compared **at the same instant**: after the robot's step `k`
//!   (`k = 1..=T`) and the environment's step `k`, the robot at time `k·dt` is compared with
//!   the true humans at time `k·dt`. Time 0 is not checked (the start is given, not planned;
//!   the social-force crowd keeps every human ≥ 1.5 m from it anyway).
//! - Collision: some robot–human centre distance `< radius` (0.5 m) at one of those instants.
//! - Minimum distance: the smallest such distance over the same instants (`inf` without humans).
//! - Reaching distance: `‖x_T − g‖`, the robot centre after the last step.
//! - Path length: `Σ ‖x_{k} − x_{k−1}‖` over the episode.
//! - Planning time: wall-clock of each `Planner::plan` call; a deadline miss is a call that took
//!   strictly longer than the deadline.

use crate::planner_config::ConfigLabel;
use flowmppi_core::{Human, Vec2};

/// Collision radius of the protocol, metres (robot–human centre distance; the core's
/// [`flowmppi_core::COLLISION_RADIUS_M`]).
pub const COLLISION_RADIUS: f32 = flowmppi_core::COLLISION_RADIUS_M;

/// The robot has reached its goal once its centre is this close, metres (for
/// [`EpisodeMetrics::reached_step`]).
pub const GOAL_TOLERANCE_M: f32 = 0.3;

/// Default planning deadline, milliseconds.
pub const DEFAULT_DEADLINE_MS: f64 = 100.0;

/// The metrics of one episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeMetrics {
    /// Scenario index.
    pub scenario: usize,
    /// Steps run.
    pub steps: usize,
    /// Whether any compared instant had a robot–human distance below the radius.
    pub collision: bool,
    /// The first step `k` (1-based instant `k·dt`) with a collision.
    pub first_collision_step: Option<usize>,
    /// Number of instants with at least one collision.
    pub collision_steps: usize,
    /// `‖x_T − g‖`, metres.
    pub reach_m: f64,
    /// Minimum robot–human distance, metres (`inf` when no human was ever present).
    pub min_dist_m: f64,
    /// Robot path length, metres.
    pub path_len_m: f64,
    /// Wall-clock time of every `plan` call, milliseconds, in step order.
    pub step_ms: Vec<f64>,
    /// Median of `step_ms` (NaN for an empty episode).
    pub step_ms_median: f64,
    /// 99th percentile of `step_ms` (see [`quantile`]).
    pub step_ms_p99: f64,
    /// Maximum of `step_ms`.
    pub step_ms_max: f64,
    /// Calls slower than the deadline.
    pub deadline_misses: usize,
    /// Calls whose anytime budget (`anytime.budget_ms`) cut flow steps or refinement modes.
    pub anytime_cuts: usize,
    /// Calls that returned an error (the robot then braked).
    pub planner_errors: usize,
    /// Steps at which a safety filter after the planner replaced its control.
    pub safety_interventions: usize,
    /// Steps that sampled cold because the warm start ran into a human's prediction.
    pub warm_restarts: usize,
    /// Steps whose plan was the previous step's, kept as a candidate and refined again
    /// (`refine.keep_previous_plan`).
    pub kept_plans: usize,
    /// Steps whose plan was the braking plan, kept as a candidate (`refine.keep_braking_plan`).
    pub braking_plans: usize,
    /// Steps whose plan was the goal plan, kept as a candidate (`refine.goal_plan_speed`).
    pub goal_plans: usize,
    /// Steps at which the goal hold braked at the goal instead of the plan (`goal_hold`).
    pub held_steps: usize,
    /// The first instant `k` (time `k·dt`) with the robot within [`GOAL_TOLERANCE_M`] of its
    /// goal, if any: the time to goal is `k·dt`.
    pub reached_step: Option<usize>,
    /// After `reached_step`, the largest distance from the goal, metres (how well the goal
    /// is held; NaN when never reached).
    pub drift_after_reach_m: f64,
}

/// Accumulates one episode's metrics step by step.
#[derive(Debug, Clone)]
pub struct MetricsAccumulator {
    scenario: usize,
    radius: f32,
    deadline_ms: f64,
    last_pos: Vec2,
    path_len: f64,
    min_dist: f64,
    first_collision: Option<usize>,
    collision_steps: usize,
    step_ms: Vec<f64>,
    deadline_misses: usize,
    anytime_cuts: usize,
    planner_errors: usize,
    safety_interventions: usize,
    warm_restarts: usize,
    kept_plans: usize,
    braking_plans: usize,
    goal_plans: usize,
    held_steps: usize,
    reached_step: Option<usize>,
    drift_after_reach: f64,
}

impl MetricsAccumulator {
    /// Starts an episode of scenario `scenario` with the robot at `start` (m).
    pub fn new(scenario: usize, start: Vec2, radius: f32, deadline_ms: f64) -> Self {
        Self {
            scenario,
            radius,
            deadline_ms,
            last_pos: start,
            path_len: 0.0,
            min_dist: f64::INFINITY,
            first_collision: None,
            collision_steps: 0,
            step_ms: Vec::new(),
            deadline_misses: 0,
            anytime_cuts: 0,
            planner_errors: 0,
            safety_interventions: 0,
            warm_restarts: 0,
            kept_plans: 0,
            braking_plans: 0,
            goal_plans: 0,
            held_steps: 0,
            reached_step: None,
            drift_after_reach: f64::NAN,
        }
    }

    /// Records the robot's distance to its goal at instant `step`, metres.
    pub fn record_goal_distance(&mut self, step: usize, d: f32) {
        match self.reached_step {
            None if d < GOAL_TOLERANCE_M => {
                self.reached_step = Some(step);
                self.drift_after_reach = f64::from(d);
            }
            Some(_) => self.drift_after_reach = self.drift_after_reach.max(f64::from(d)),
            None => {}
        }
    }

    /// Records that a safety filter replaced the planner's control at this step.
    pub fn record_intervention(&mut self) {
        self.safety_interventions += 1;
    }

    /// Records that the planner sampled cold at this step because its warm start ran into a
    /// human's prediction.
    pub fn record_restart(&mut self) {
        self.warm_restarts += 1;
    }

    /// Records that this step's plan was the previous step's, kept as a candidate.
    pub fn record_kept_plan(&mut self) {
        self.kept_plans += 1;
    }

    /// Records that this step's plan was the braking plan, kept as a candidate.
    pub fn record_braking_plan(&mut self) {
        self.braking_plans += 1;
    }

    /// Records that this step's plan was the goal plan, kept as a candidate.
    pub fn record_goal_plan(&mut self) {
        self.goal_plans += 1;
    }

    /// Records that the goal hold braked at the goal at this step.
    pub fn record_held_goal(&mut self) {
        self.held_steps += 1;
    }

    /// Records that the planner's anytime budget cut work at this step.
    pub fn record_cut(&mut self) {
        self.anytime_cuts += 1;
    }

    /// Records one `plan` call: its wall-clock time (ms) and whether it failed.
    pub fn record_plan(&mut self, ms: f64, failed: bool) {
        self.step_ms.push(ms);
        if ms > self.deadline_ms {
            self.deadline_misses += 1;
        }
        if failed {
            self.planner_errors += 1;
        }
    }

    /// Records instant `step` (time `step·dt`): the robot centre and the true humans, both at
    /// that instant.
    pub fn record_instant(&mut self, step: usize, robot: Vec2, humans: &[Human]) {
        self.path_len += (robot - self.last_pos).norm() as f64;
        self.last_pos = robot;
        let mut hit = false;
        for h in humans {
            let d = (robot - h.pos).norm();
            if !d.is_finite() {
                continue;
            }
            self.min_dist = self.min_dist.min(d as f64);
            hit |= d < self.radius;
        }
        if hit {
            self.collision_steps += 1;
            self.first_collision.get_or_insert(step);
        }
    }

    /// Ends the episode with the robot's goal `goal` (m).
    pub fn finish(self, goal: Vec2) -> EpisodeMetrics {
        let mut sorted = self.step_ms.clone();
        sorted.sort_by(f64::total_cmp);
        EpisodeMetrics {
            scenario: self.scenario,
            steps: self.step_ms.len(),
            collision: self.first_collision.is_some(),
            first_collision_step: self.first_collision,
            collision_steps: self.collision_steps,
            reach_m: (self.last_pos - goal).norm() as f64,
            min_dist_m: self.min_dist,
            path_len_m: self.path_len,
            step_ms_median: quantile(&sorted, 0.5),
            step_ms_p99: quantile(&sorted, 0.99),
            step_ms_max: sorted.last().copied().unwrap_or(f64::NAN),
            step_ms: self.step_ms,
            deadline_misses: self.deadline_misses,
            anytime_cuts: self.anytime_cuts,
            planner_errors: self.planner_errors,
            safety_interventions: self.safety_interventions,
            warm_restarts: self.warm_restarts,
            kept_plans: self.kept_plans,
            braking_plans: self.braking_plans,
            goal_plans: self.goal_plans,
            held_steps: self.held_steps,
            reached_step: self.reached_step,
            drift_after_reach_m: self.drift_after_reach,
        }
    }
}

/// The `q`-quantile of ascending `sorted` by linear interpolation between closest ranks
/// (NumPy's default): position `q·(n−1)`. NaN for an empty slice; `q` is clamped to [0, 1].
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let q = if q.is_nan() { 0.5 } else { q.clamp(0.0, 1.0) };
    let pos = q * (sorted.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = pos.ceil() as usize;
    let f = pos - lo as f64;
    if lo == hi { sorted[lo] } else { sorted[lo] + (sorted[hi] - sorted[lo]) * f }
}

/// The Wilson score interval of a rate of `k` in `n` at 95 % (z = 1.96), as fractions
/// `(low, high)`; `(0, 1)` for `n = 0`.
pub fn wilson95(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (z, n_f) = (1.96f64, n as f64);
    let p = k as f64 / n_f;
    let d = 1.0 + z * z / n_f;
    let c = (p + z * z / (2.0 * n_f)) / d;
    let h = z * (p * (1.0 - p) / n_f + z * z / (4.0 * n_f * n_f)).sqrt() / d;
    ((c - h).max(0.0), (c + h).min(1.0))
}

/// The summary over a set of episodes, printed as the last line of `flowmppi eval`.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Environment name (`sfm`, `sfm-noisy`, `ucy`, ...).
    pub env: String,
    /// Robot model name (`unicycle`, `double-integrator`).
    pub dynamics: String,
    /// Planner name.
    pub planner: String,
    /// Number of episodes.
    pub scenarios: usize,
    /// Percentage of episodes with a collision.
    pub collision_pct: f64,
    /// Mean reaching distance over episodes, m.
    pub reach_m: f64,
    /// Mean of the per-episode minimum distances over the episodes that had humans, m.
    pub min_dist_m: f64,
    /// Median planning time over all steps of all episodes, ms.
    pub step_ms_median: f64,
    /// 99th percentile of the planning time over all steps of all episodes, ms.
    pub step_ms_p99: f64,
    /// Total deadline misses.
    pub deadline_misses: usize,
    /// Total steps whose anytime budget cut work.
    pub anytime_cuts: usize,
    /// Total planner errors.
    pub planner_errors: usize,
    /// Total steps at which a safety filter replaced the planner's control.
    pub safety_interventions: usize,
    /// Total steps that sampled cold because the warm start ran into a human's prediction.
    pub warm_restarts: usize,
    /// Total steps whose plan was the previous step's, kept as a candidate.
    pub kept_plans: usize,
    /// Total steps whose plan was the braking plan, kept as a candidate.
    pub braking_plans: usize,
    /// Total steps whose plan was the goal plan, kept as a candidate.
    pub goal_plans: usize,
    /// Total steps at which the goal hold braked at the goal.
    pub held_steps: usize,
    /// The planner configuration ([`ConfigLabel`]'s text), empty when not recorded.
    pub config: String,
}

impl Summary {
    /// This summary with the planner configuration that made it.
    pub fn with_config(mut self, label: &ConfigLabel) -> Self {
        self.config = label.to_string();
        self
    }

    /// Summarises `episodes`.
    pub fn new(env: &str, dynamics: &str, planner: &str, episodes: &[EpisodeMetrics]) -> Self {
        let n = episodes.len();
        let mean = |v: &mut dyn Iterator<Item = f64>| {
            let (s, c) = v.fold((0.0, 0usize), |(s, c), x| (s + x, c + 1));
            if c == 0 { f64::NAN } else { s / c as f64 }
        };
        let collisions = episodes.iter().filter(|e| e.collision).count();
        let mut all: Vec<f64> = episodes.iter().flat_map(|e| e.step_ms.iter().copied()).collect();
        all.sort_by(f64::total_cmp);
        let mut finite_min = episodes.iter().map(|e| e.min_dist_m).filter(|d| d.is_finite());
        Self {
            env: env.to_owned(),
            dynamics: dynamics.to_owned(),
            planner: planner.to_owned(),
            scenarios: n,
            collision_pct: if n == 0 { f64::NAN } else { 100.0 * collisions as f64 / n as f64 },
            reach_m: mean(&mut episodes.iter().map(|e| e.reach_m)),
            min_dist_m: if episodes.iter().any(|e| e.min_dist_m.is_finite()) {
                mean(&mut finite_min)
            } else {
                f64::INFINITY
            },
            step_ms_median: quantile(&all, 0.5),
            step_ms_p99: quantile(&all, 0.99),
            deadline_misses: episodes.iter().map(|e| e.deadline_misses).sum(),
            anytime_cuts: episodes.iter().map(|e| e.anytime_cuts).sum(),
            planner_errors: episodes.iter().map(|e| e.planner_errors).sum(),
            safety_interventions: episodes.iter().map(|e| e.safety_interventions).sum(),
            warm_restarts: episodes.iter().map(|e| e.warm_restarts).sum(),
            kept_plans: episodes.iter().map(|e| e.kept_plans).sum(),
            braking_plans: episodes.iter().map(|e| e.braking_plans).sum(),
            goal_plans: episodes.iter().map(|e| e.goal_plans).sum(),
            held_steps: episodes.iter().map(|e| e.held_steps).sum(),
            config: String::new(),
        }
    }
}

impl std::fmt::Display for Summary {
    /// `summary env=… dynamics=… planner=… scenarios=… collision_pct=x.xx reach_m=x.xxx
    /// min_dist_m=x.xxx step_ms_median=x.xxx step_ms_p99=x.xxx deadline_misses=n`, then the
    /// configuration (`config=NAME config_sha256=HEX16 [config_set=…]`) when recorded.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "summary env={} dynamics={} planner={} scenarios={} collision_pct={:.2} reach_m={:.3} min_dist_m={:.3} \
             step_ms_median={:.3} step_ms_p99={:.3} deadline_misses={}",
            self.env,
            self.dynamics,
            self.planner,
            self.scenarios,
            self.collision_pct,
            self.reach_m,
            self.min_dist_m,
            self.step_ms_median,
            self.step_ms_p99,
            self.deadline_misses
        )?;
        if self.anytime_cuts > 0 {
            write!(f, " anytime_cuts={}", self.anytime_cuts)?;
        }
        if self.safety_interventions > 0 {
            write!(f, " safety_interventions={}", self.safety_interventions)?;
        }
        if self.warm_restarts > 0 {
            write!(f, " warm_restarts={}", self.warm_restarts)?;
        }
        if self.kept_plans > 0 {
            write!(f, " kept_plans={}", self.kept_plans)?;
        }
        if self.braking_plans > 0 {
            write!(f, " braking_plans={}", self.braking_plans)?;
        }
        if self.goal_plans > 0 {
            write!(f, " goal_plans={}", self.goal_plans)?;
        }
        if self.held_steps > 0 {
            write!(f, " held_steps={}", self.held_steps)?;
        }
        if !self.config.is_empty() {
            write!(f, " {}", self.config)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn human(x: f32, y: f32) -> Human {
        Human::new(Vec2::new(x, y), Vec2::zeros())
    }

    #[test]
    fn time_to_goal_and_how_well_it_is_held() {
        let mut m = MetricsAccumulator::new(0, Vec2::zeros(), COLLISION_RADIUS, 100.0);
        for (k, d) in [(1, 2.0), (2, 0.35), (3, 0.29), (4, 0.1), (5, 0.45), (6, 0.2)] {
            m.record_goal_distance(k, d);
        }
        let e = m.finish(Vec2::zeros());
        assert_eq!(e.reached_step, Some(3), "first instant strictly within 0.3 m");
        assert!((e.drift_after_reach_m - 0.45).abs() < 1e-6);
        let never = MetricsAccumulator::new(0, Vec2::zeros(), COLLISION_RADIUS, 100.0).finish(Vec2::zeros());
        assert_eq!(never.reached_step, None);
        assert!(never.drift_after_reach_m.is_nan());
    }

    #[test]
    fn collision_fires_strictly_below_the_radius() {
        let mut m = MetricsAccumulator::new(0, Vec2::zeros(), COLLISION_RADIUS, 100.0);
        m.record_instant(1, Vec2::new(0.0, 0.0), &[human(0.5, 0.0), human(3.0, 0.0)]);
        assert!(m.first_collision.is_none(), "exactly 0.5 m is not a collision");
        m.record_instant(2, Vec2::new(0.0, 0.0), &[human(0.0, 0.499)]);
        m.record_instant(3, Vec2::new(0.0, 0.0), &[human(0.0, 0.3)]);
        let e = m.finish(Vec2::new(3.0, 4.0));
        assert!(e.collision);
        assert_eq!(e.first_collision_step, Some(2));
        assert_eq!(e.collision_steps, 2);
        assert!((e.min_dist_m - 0.3).abs() < 1e-6);
        assert!((e.reach_m - 5.0).abs() < 1e-6);
    }

    #[test]
    fn path_length_and_no_humans() {
        let mut m = MetricsAccumulator::new(4, Vec2::zeros(), COLLISION_RADIUS, 100.0);
        m.record_instant(1, Vec2::new(3.0, 0.0), &[]);
        m.record_instant(2, Vec2::new(3.0, 4.0), &[human(f32::NAN, 0.0)]);
        let e = m.finish(Vec2::new(3.0, 4.0));
        assert!(!e.collision);
        assert_eq!(e.min_dist_m, f64::INFINITY);
        assert!((e.path_len_m - 7.0).abs() < 1e-9);
        assert_eq!(e.reach_m, 0.0);
        assert!(e.step_ms_median.is_nan());
    }

    #[test]
    fn timing_quantiles_misses_and_errors() {
        let mut m = MetricsAccumulator::new(0, Vec2::zeros(), COLLISION_RADIUS, 100.0);
        for (i, ms) in [5.0, 1.0, 100.0, 100.5, 3.0].into_iter().enumerate() {
            m.record_plan(ms, i == 1);
        }
        let e = m.finish(Vec2::zeros());
        assert_eq!(e.deadline_misses, 1, "100 ms is on time, 100.5 ms is late");
        assert_eq!(e.planner_errors, 1);
        assert_eq!(e.step_ms_median, 5.0);
        assert_eq!(e.step_ms_max, 100.5);
        assert!((e.step_ms_p99 - (100.0 + 0.5 * 0.96)).abs() < 1e-9);
    }

    #[test]
    fn wilson_interval_matches_known_values() {
        // 3 of 300 (1 %): 0.34 % .. 2.90 %; 0 of 300: 0 .. 1.26 %.
        let (lo, hi) = wilson95(3, 300);
        assert!((lo - 0.00340).abs() < 5e-5 && (hi - 0.02897).abs() < 5e-5, "{lo} {hi}");
        let (lo, hi) = wilson95(0, 300);
        assert!(lo == 0.0 && (hi - 0.01264).abs() < 5e-5, "{hi}");
        assert_eq!(wilson95(0, 0), (0.0, 1.0));
        let (lo, hi) = wilson95(10, 10);
        assert!(hi == 1.0 && lo > 0.69);
    }

    #[test]
    fn quantile_edges() {
        assert!(quantile(&[], 0.5).is_nan());
        assert_eq!(quantile(&[2.0], 0.99), 2.0);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.5), 2.5);
        assert_eq!(quantile(&[1.0, 2.0], 7.0), 2.0);
    }

    #[test]
    fn summary_line_format() {
        let mk = |collision, reach, min| EpisodeMetrics {
            scenario: 0,
            steps: 2,
            collision,
            first_collision_step: None,
            collision_steps: 0,
            reach_m: reach,
            min_dist_m: min,
            path_len_m: 0.0,
            step_ms: vec![1.0, 3.0],
            step_ms_median: 2.0,
            step_ms_p99: 3.0,
            step_ms_max: 3.0,
            deadline_misses: 1,
            anytime_cuts: 0,
            planner_errors: 0,
            safety_interventions: 0,
            warm_restarts: 0,
            kept_plans: 0,
            braking_plans: 0,
            goal_plans: 0,
            held_steps: 0,
            reached_step: None,
            drift_after_reach_m: f64::NAN,
        };
        let s = Summary::new("sfm", "unicycle", "mppi", &[mk(true, 1.0, 0.4), mk(false, 2.0, f64::INFINITY)]);
        assert_eq!(
            s.to_string(),
            "summary env=sfm dynamics=unicycle planner=mppi scenarios=2 collision_pct=50.00 reach_m=1.500 \
             min_dist_m=0.400 step_ms_median=2.000 step_ms_p99=3.000 deadline_misses=2"
        );
        let label = ConfigLabel { name: "a.toml".into(), sha256: "0123456789abcdef".into(), sets: String::new() };
        assert!(
            s.with_config(&label)
                .to_string()
                .ends_with("deadline_misses=2 config=a.toml config_sha256=0123456789abcdef")
        );
    }
}
