//! Wall-clock anytime budgets on the host: `[anytime]` of a planner configuration.
//!
//! The core's planners take any [`Budget`] through [`Planner::plan_within`] and tell it of each
//! piece of work as they finish it (a flow step, a refined mode); this module gives them one
//! over the host's monotonic clock that **predicts**: it stops before the piece that would not
//! fit, not after the budget has run out. [`Anytime`] wraps a planner so that its every `plan`
//! runs under such a budget, and the episode driver (and everything built on it) needs no
//! change.
//!
//! # What is predicted
//! A step is a sequence of events ([`flowmppi_core::budget`] gives the order): the flow steps,
//! then (CFM-MPPI) the refined modes, then the return. [`Anytime`] keeps, across steps, an
//! estimate of four durations, milliseconds of wall time:
//! - **flow**: one flow step (the first of a step also pays the step's set-up);
//! - **bridge**: from the last flow step to the first mode done (tracking and costing the
//!   samples, the selection, the first mode), or to the return for a planner without modes;
//! - **mode**: one more refined mode;
//! - **tail**: from the last mode to the return (the refined costs, the warm start, a safety
//!   filter).
//!
//! At a flow step done at `t` ms the planner goes on when `t + (1 + margin)·(flow + bridge +
//! tail) ≤ budget_ms` (one more flow step, then what must follow it); at a mode, when
//! `t + (1 + margin)·(mode + tail) ≤ budget_ms`. An estimate follows its measurements by a
//! fast-attack, slow-release rule: a longer measurement replaces it, a shorter one pulls it
//! down by `release` of the difference, so a slow step is remembered for a while and the
//! shrinking horizon's cheaper steps are learned gradually.
//!
//! Until a duration has been measured once it counts as infinite: the planner's first step
//! under a budget does the least work (one flow step, one mode) and measures what it did. At a
//! new episode ([`Planner::reset`]) every estimate goes back up to the longest measurement of
//! its kind: an episode's first step (cold, and under the shrinking horizon the longest plan)
//! is its costliest, and the last episode's one-step plans had pulled the estimates down.
//!
//! Not deterministic: which steps are cut depends on the machine and its load.

use flowmppi_core::{
    Error, Observation, Plan, Planner,
    budget::{Budget, Work},
};
use std::time::Instant;

/// The `[anytime]` settings: a wall-clock budget per planning step and how it is predicted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnytimeParams {
    /// Wall-clock budget of one planning step, milliseconds (0: none).
    pub budget_ms: f64,
    /// Safety factor on every predicted duration: `(1 + margin)·estimate` (default 0.25).
    pub margin: f64,
    /// Share of the difference by which a shorter measurement pulls its estimate down, per
    /// measurement, in (0, 1] (default 0.05; 1 forgets at once).
    pub release: f64,
}

impl AnytimeParams {
    /// No budget.
    pub const OFF: Self = Self { budget_ms: 0.0, margin: 0.25, release: 0.05 };

    /// Whether a budget is set.
    pub fn is_on(&self) -> bool {
        self.budget_ms > 0.0
    }
}

impl Default for AnytimeParams {
    fn default() -> Self {
        Self::OFF
    }
}

/// One learned duration (module docs), milliseconds: the estimate in force and the longest
/// ever measured; `None` until first measured.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Duration {
    now: Option<f64>,
    peak: Option<f64>,
}

impl Duration {
    /// A longer measurement replaces the estimate, a shorter one pulls it down by `release`
    /// of the difference; a non-finite one is ignored.
    fn learn(&mut self, ms: f64, release: f64) {
        if !ms.is_finite() {
            return;
        }
        self.now = Some(match self.now {
            Some(e) if ms < e => e + release * (ms - e),
            _ => ms,
        });
        self.peak = Some(self.peak.map_or(ms, |p| p.max(ms)));
    }

    /// The estimate, infinite while unknown.
    fn get(&self) -> f64 {
        self.now.unwrap_or(f64::INFINITY)
    }
}

/// The learned durations (module docs).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Estimates {
    flow: Duration,
    bridge: Duration,
    mode: Duration,
    tail: Duration,
    /// Whether the planner has ever reported a refined mode (CFM has none).
    has_modes: bool,
}

impl Estimates {
    /// At a new episode every estimate goes back up to its peak: an episode's first step is
    /// its costliest (cold start, and under the shrinking horizon the longest plan), while the
    /// last episode's final steps (one-step plans) pulled the estimates down.
    fn restore_peaks(&mut self) {
        for d in [&mut self.flow, &mut self.bridge, &mut self.mode, &mut self.tail] {
            d.now = d.peak;
        }
    }
}

/// Where a step is, between two budget calls.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Last {
    Start,
    Flow,
    Mode,
}

/// The predicting budget of one step (module docs), over a clock `now` that gives
/// milliseconds since the step began.
struct Predictive<'a, C: FnMut() -> f64> {
    now: C,
    params: AnytimeParams,
    est: &'a mut Estimates,
    last: Last,
    last_ms: f64,
}

impl<'a, C: FnMut() -> f64> Predictive<'a, C> {
    fn new(now: C, params: AnytimeParams, est: &'a mut Estimates) -> Self {
        Self { now, params, est, last: Last::Start, last_ms: 0.0 }
    }

    /// Learns what ran after the last event, at the step's end (`end_ms`).
    fn finish(self, end_ms: f64) {
        let dt = end_ms - self.last_ms;
        match self.last {
            Last::Flow => self.est.bridge.learn(dt, self.params.release),
            Last::Mode => self.est.tail.learn(dt, self.params.release),
            Last::Start => {}
        }
    }
}

impl<C: FnMut() -> f64> Budget for Predictive<'_, C> {
    fn spend(&mut self, work: Work) -> bool {
        let t = (self.now)();
        let dt = t - self.last_ms;
        let (r, e) = (self.params.release, &mut *self.est);
        let rest = match work {
            Work::FlowStep { .. } => {
                e.flow.learn(dt, r);
                self.last = Last::Flow;
                let tail = if e.has_modes { e.tail.get() } else { 0.0 };
                e.flow.get() + e.bridge.get() + tail
            }
            Work::Mode { .. } => {
                e.has_modes = true;
                if self.last == Last::Mode {
                    e.mode.learn(dt, r);
                } else {
                    e.bridge.learn(dt, r);
                    // Until one is measured alone, a mode costs at most what ran before it.
                    if e.mode.now.is_none() {
                        e.mode = e.bridge;
                    }
                }
                self.last = Last::Mode;
                e.mode.get() + e.tail.get()
            }
        };
        self.last_ms = t;
        // NaN (a clock that went wrong) stops too.
        let fits = t + (1.0 + self.params.margin) * rest <= self.params.budget_ms;
        !fits
    }
}

/// A planner whose every [`Planner::plan`] runs under a predicting wall-clock budget (module
/// docs); the estimates carry over from step to step and episode to episode.
pub struct Anytime<P> {
    inner: P,
    params: AnytimeParams,
    est: Estimates,
}

impl<P: Planner> Anytime<P> {
    /// Wraps `inner` with the budget of `params`.
    pub fn new(inner: P, params: AnytimeParams) -> Self {
        Self { inner, params, est: Estimates::default() }
    }

    fn plan_with(&mut self, obs: &Observation<'_>, outer: Option<&mut dyn Budget>) -> Result<Plan<'_>, Error> {
        let start = Instant::now();
        let ms = move || start.elapsed().as_secs_f64() * 1e3;
        let mut budget = Predictive::new(ms, self.params, &mut self.est);
        let out = match outer {
            Some(b) => self.inner.plan_within(obs, &mut Both(&mut budget, b)),
            None => self.inner.plan_within(obs, &mut budget),
        };
        if out.is_ok() {
            budget.finish(ms());
        }
        out
    }
}

impl<P: Planner> Planner for Anytime<P> {
    fn plan(&mut self, obs: &Observation<'_>) -> Result<Plan<'_>, Error> {
        self.plan_with(obs, None)
    }

    /// The tighter of the two budgets: `budget` and this wrapper's clock.
    fn plan_within(&mut self, obs: &Observation<'_>, budget: &mut dyn Budget) -> Result<Plan<'_>, Error> {
        self.plan_with(obs, Some(budget))
    }

    /// A new episode: the estimates go back up to their peaks (see `Estimates`).
    fn reset(&mut self, seed: u64) {
        self.est.restore_peaks();
        self.inner.reset(seed);
    }

    flowmppi_core::forward_to_inner!(inner; last_step_intervened, last_step_cut, last_step_restarted,
        last_step_kept_plan, last_step_braking_plan, last_step_goal_plan, last_step_held_goal);
}

/// Spent when either is (both hear of every piece of work).
struct Both<'a, 'b>(&'a mut dyn Budget, &'b mut dyn Budget);

impl Budget for Both<'_, '_> {
    fn spend(&mut self, work: Work) -> bool {
        let a = self.0.spend(work);
        let b = self.1.spend(work);
        a || b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::baseline::StraightToGoal;
    use flowmppi_core::budget::WorkBudget;

    /// A known duration of `ms`.
    fn d(ms: f64) -> Duration {
        Duration { now: Some(ms), peak: Some(ms) }
    }

    const FLOW: Work = Work::FlowStep { evaluations: 200 };
    const MODE: Work = Work::Mode { rollouts: 200 };

    fn params(budget_ms: f64) -> AnytimeParams {
        AnytimeParams { budget_ms, margin: 0.0, release: 0.5 }
    }

    /// Replays one step whose `events` (a piece of work and when it is done, ms) end at `end`:
    /// the budget's answers.
    fn step(est: &mut Estimates, p: AnytimeParams, events: &[(Work, f64)], end: f64) -> Vec<bool> {
        let mut times = events.iter().map(|e| e.1);
        let mut b = Predictive::new(|| times.next().unwrap_or(end), p, est);
        let answers = events.iter().map(|(w, _)| b.spend(*w)).collect();
        b.finish(end);
        answers
    }

    #[test]
    fn the_first_step_does_the_least_work_and_measures_it() {
        let mut est = Estimates::default();
        // Nothing known: stop after the first flow step and after the first mode.
        assert_eq!(step(&mut est, params(10.0), &[(FLOW, 1.0), (MODE, 3.0)], 3.5), [true, true]);
        assert_eq!(est.flow.now, Some(1.0));
        assert_eq!(est.bridge.now, Some(2.0));
        assert_eq!(est.mode.now, Some(2.0), "a mode is bounded by the bridge until measured");
        assert_eq!(est.tail.now, Some(0.5));
        assert!(est.has_modes);
    }

    #[test]
    fn a_step_goes_on_while_the_next_piece_and_what_must_follow_fit() {
        let known = Estimates { flow: d(1.0), bridge: d(2.0), mode: d(1.0), tail: d(0.5), has_modes: true };
        // Flow steps of 1 ms: after one done at t, go on while t + 1 + 2 + 0.5 ≤ 10.
        let ev: Vec<_> = (1..=7).map(|t| (FLOW, f64::from(t))).collect();
        let mut est = known;
        assert_eq!(step(&mut est, params(10.0), &ev, 9.5), [false, false, false, false, false, false, true]);
        // Modes of 1 ms after a bridge of 2: after one done at t, go on while t + 1 + 0.5 ≤ 10.
        let mut ev = vec![(FLOW, 1.0)];
        ev.extend((3..=9).map(|t| (MODE, f64::from(t))));
        let mut est = known;
        assert_eq!(step(&mut est, params(10.0), &ev, 9.5), [false, false, false, false, false, false, false, true]);
        // The margin makes every prediction longer: t + 2·3.5 ≤ 10.
        let ev: Vec<_> = (1..=4).map(|t| (FLOW, f64::from(t))).collect();
        let mut est = known;
        let p = AnytimeParams { margin: 1.0, ..params(10.0) };
        assert_eq!(step(&mut est, p, &ev, 6.0), [false, false, false, true]);
        // A slow piece is learned at once and cuts the step.
        let mut est = known;
        assert_eq!(step(&mut est, params(10.0), &[(FLOW, 1.0), (FLOW, 5.0)], 7.5), [false, true]);
        assert_eq!(est.flow.now, Some(4.0));
    }

    #[test]
    fn estimates_attack_fast_and_release_slowly() {
        let mut e = d(2.0);
        e.learn(4.0, 0.25);
        assert_eq!(e.now, Some(4.0), "a longer measurement replaces the estimate");
        e.learn(0.0, 0.25);
        assert_eq!(e.now, Some(3.0), "a shorter one pulls it down by `release` of the difference");
        e.learn(f64::NAN, 0.25);
        assert_eq!(e.now, Some(3.0), "a non-finite one is ignored");
        assert_eq!(e.peak, Some(4.0));
    }

    #[test]
    fn a_new_episode_restores_every_estimate_to_its_peak() {
        let mut est = Estimates::default();
        // An episode's long first step, then short ones that pull the estimates down.
        step(&mut est, params(100.0), &[(FLOW, 4.0), (MODE, 10.0)], 12.0);
        for _ in 0..20 {
            step(&mut est, params(100.0), &[(FLOW, 1.0), (MODE, 2.0)], 2.5);
        }
        assert!(est.flow.get() < 2.0 && est.bridge.get() < 3.0, "{est:?}");
        est.restore_peaks();
        assert_eq!((est.flow.now, est.bridge.now, est.tail.now), (Some(4.0), Some(6.0), Some(2.0)));
        // The wrapper does it on reset.
        let mut a = Anytime::new(StraightToGoal::new(flowmppi_core::RobotKind::Unicycle.model(), 1.0, 10), params(5.0));
        a.est = est;
        a.est.flow.now = Some(0.1);
        a.reset(1);
        assert_eq!(a.est.flow.now, Some(4.0));
    }

    #[test]
    fn a_planner_without_modes_is_predicted_by_its_flow_steps_and_bridge() {
        let mut est = Estimates::default();
        assert_eq!(step(&mut est, params(10.0), &[(FLOW, 1.0)], 2.0), [true]);
        assert_eq!((est.flow.now, est.bridge.now, est.has_modes), (Some(1.0), Some(1.0), false));
        // One more flow step and the bridge, 1 + 1 from t: go on while t ≤ 8.
        let ev: Vec<_> = (1..=9).map(|t| (FLOW, f64::from(t))).collect();
        assert_eq!(
            step(&mut est, params(10.0), &ev, 10.0),
            [false, false, false, false, false, false, false, false, true]
        );
    }

    #[test]
    fn both_budgets_hear_every_piece() {
        let mut est = Estimates::default();
        let mut p = Predictive::new(|| 0.0, AnytimeParams { budget_ms: 1e6, ..AnytimeParams::OFF }, &mut est);
        let mut w = WorkBudget::new(10, 10);
        // The clock stands still, but the bridge is not known yet: the predicting budget says
        // stop both times, the work budget the second time; both hear both pieces.
        let mut both = Both(&mut p, &mut w);
        assert!(both.spend(Work::FlowStep { evaluations: 5 }));
        assert!(both.spend(Work::FlowStep { evaluations: 5 }));
        assert_eq!(w.spent(), (10, 0));
        let mut est = Estimates { flow: d(0.0), bridge: d(0.0), ..Estimates::default() };
        let mut p = Predictive::new(|| 0.0, AnytimeParams { budget_ms: 1e6, ..AnytimeParams::OFF }, &mut est);
        assert!(!p.spend(Work::FlowStep { evaluations: 5 }));
    }
}
