//! Wall-clock anytime budgets on the host: `anytime.budget_ms` of a planner configuration.
//!
//! The core's planners take any [`Budget`] through [`Planner::plan_within`]; this module gives
//! them one over the host's monotonic clock, and a planner wrapper whose `plan` runs every
//! step under a fresh budget, so that the episode driver (and everything built on it) needs no
//! change.

use flowmppi_core::{
    Error, Observation, Plan, Planner, Vec2,
    budget::{Budget, Work},
};
use std::time::{Duration, Instant};

/// A budget that is spent once `limit` has passed since it was made.
#[derive(Debug, Clone, Copy)]
pub struct WallClock {
    start: Instant,
    limit: Duration,
}

impl WallClock {
    /// A budget of `ms` milliseconds from now (a negative or NaN `ms` is spent at once).
    pub fn starting_now(ms: f64) -> Self {
        let limit = Duration::try_from_secs_f64(ms / 1e3).unwrap_or(Duration::ZERO);
        Self { start: Instant::now(), limit }
    }
}

impl Budget for WallClock {
    fn spend(&mut self, _work: Work) -> bool {
        self.start.elapsed() >= self.limit
    }
}

/// A planner whose every [`Planner::plan`] runs under a fresh [`WallClock`] budget of `ms`.
pub struct Anytime<P> {
    inner: P,
    ms: f64,
}

impl<P: Planner> Anytime<P> {
    /// Wraps `inner` with a budget of `ms` milliseconds per step.
    pub fn new(inner: P, ms: f64) -> Self {
        Self { inner, ms }
    }
}

impl<P: Planner> Planner for Anytime<P> {
    fn plan(&mut self, obs: &Observation<'_>) -> Result<Plan<'_>, Error> {
        let mut budget = WallClock::starting_now(self.ms);
        self.inner.plan_within(obs, &mut budget)
    }

    /// The tighter of the two budgets: `budget` and this wrapper's clock.
    fn plan_within(&mut self, obs: &Observation<'_>, budget: &mut dyn Budget) -> Result<Plan<'_>, Error> {
        let mut both = Both(WallClock::starting_now(self.ms), budget);
        self.inner.plan_within(obs, &mut both)
    }

    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
    }

    fn name(&self) -> &'static str {
        self.inner.name()
    }

    fn candidates(&self, visit: &mut dyn FnMut(usize, &[Vec2])) {
        self.inner.candidates(visit);
    }

    fn last_step_intervened(&self) -> bool {
        self.inner.last_step_intervened()
    }

    fn last_step_cut(&self) -> bool {
        self.inner.last_step_cut()
    }
}

/// Spent when either is (both hear of every piece of work).
struct Both<'a>(WallClock, &'a mut dyn Budget);

impl Budget for Both<'_> {
    fn spend(&mut self, work: Work) -> bool {
        let a = self.0.spend(work);
        let b = self.1.spend(work);
        a || b
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use flowmppi_core::budget::WorkBudget;

    #[test]
    fn a_wall_clock_budget_is_spent_after_its_time() {
        let mut b = WallClock::starting_now(1e6);
        assert!(!b.spend(Work::Mode { rollouts: 1 }));
        let mut b = WallClock::starting_now(0.0);
        assert!(b.spend(Work::Mode { rollouts: 1 }));
        assert!(WallClock::starting_now(f64::NAN).spend(Work::Mode { rollouts: 1 }));
        let mut w = WorkBudget::new(10, 10);
        let mut both = Both(WallClock::starting_now(1e6), &mut w);
        assert!(!both.spend(Work::FlowStep { evaluations: 5 }));
        assert!(both.spend(Work::FlowStep { evaluations: 5 }));
        assert_eq!(w.spent(), (10, 0));
    }
}
