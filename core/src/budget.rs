//! Anytime planning: a per-step budget that the CFM planners consult between stages.
//!
//! [`Planner::plan_within`](crate::Planner::plan_within) takes a [`Budget`]. The planner
//! reports each piece of work as it finishes it ([`Budget::spend`]); when the budget answers
//! `true`, the step wraps up with what it has, in this documented order:
//!
//! 1. **Flow steps.** The guided sampler reports each flow step (`S` network evaluations).
//!    When told to stop after step `i`, that step integrates straight to τ = 1
//!    (`z += (1 − τ_i)·ṽ`, the one-jump estimate along the guided velocity it has just
//!    computed) and the rest of the schedule is skipped. At least one flow step always runs.
//! 2. **Refinement modes.** Mode-selective MPPI reports each refined mode (its rollouts). When
//!    told to stop, it refines no further mode and the cheapest of those refined so far is
//!    executed. At least one mode is always refined.
//!
//! So a step never returns without a plan, and the least a step does is one flow step, the
//! tracking and costing of the `S` samples, and one refined mode. [`Unlimited`] (what
//! [`Planner::plan`](crate::Planner::plan) uses) never stops anything: a planner gives the
//! same bits with it as without a budget. [`WorkBudget`] counts work, so it is deterministic
//! and portable (a microcontroller's instructions per evaluation are fixed); a host can
//! implement `Budget` over a wall clock, a microcontroller over a hardware timer.

/// What a planner reports to its [`Budget`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Work {
    /// One flow step of guided sampling: `evaluations` network evaluations (one per sample).
    FlowStep {
        /// Network evaluations of the step.
        evaluations: u32,
    },
    /// One mode refined by MPPI: `rollouts` perturbed rollouts.
    Mode {
        /// Rollouts of the mode's MPPI run.
        rollouts: u32,
    },
}

/// A per-step budget.
///
/// Contract: [`Budget::spend`] is called after each piece of work, in order; once it has
/// returned `true` the planner asks no more within that step for the same stage, and it may
/// ask again in a later stage (e.g. after the flow steps for the modes), where a budget that
/// is spent should answer `true` again. It must not panic.
pub trait Budget {
    /// Records `work`, just done; `true` when the step must wrap up now.
    fn spend(&mut self, work: Work) -> bool;
}

/// No limit: nothing is ever cut.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Unlimited;

impl Budget for Unlimited {
    #[inline]
    fn spend(&mut self, _work: Work) -> bool {
        false
    }
}

/// A budget in work units: at most `evaluations` network evaluations for the flow steps and
/// `rollouts` rollouts for the refinement modes per step. Each stage is cut when its own
/// limit is reached (as the [module docs](self) say). Deterministic: the same limits cut the
/// same steps on every target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WorkBudget {
    /// Most network evaluations.
    pub evaluations: u32,
    /// Most refinement rollouts.
    pub rollouts: u32,
    spent_evaluations: u32,
    spent_rollouts: u32,
}

impl WorkBudget {
    /// A fresh budget of `evaluations` network evaluations and `rollouts` rollouts.
    pub const fn new(evaluations: u32, rollouts: u32) -> Self {
        Self { evaluations, rollouts, spent_evaluations: 0, spent_rollouts: 0 }
    }

    /// Network evaluations and rollouts recorded so far.
    pub const fn spent(&self) -> (u32, u32) {
        (self.spent_evaluations, self.spent_rollouts)
    }
}

impl Budget for WorkBudget {
    fn spend(&mut self, work: Work) -> bool {
        match work {
            Work::FlowStep { evaluations } => {
                self.spent_evaluations = self.spent_evaluations.saturating_add(evaluations);
                self.spent_evaluations >= self.evaluations
            }
            Work::Mode { rollouts } => {
                self.spent_rollouts = self.spent_rollouts.saturating_add(rollouts);
                self.spent_rollouts >= self.rollouts
            }
        }
    }
}

impl<B: Budget + ?Sized> Budget for &mut B {
    fn spend(&mut self, work: Work) -> bool {
        (**self).spend(work)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn work_budget_stops_each_stage_at_its_limit() {
        let mut b = WorkBudget::new(80, 100);
        assert!(!b.spend(Work::FlowStep { evaluations: 40 }));
        assert!(b.spend(Work::FlowStep { evaluations: 40 }));
        // The evaluations are spent, the rollouts are not.
        assert!(!b.spend(Work::Mode { rollouts: 16 }));
        let mut b = WorkBudget::new(1000, 32);
        assert!(!b.spend(Work::Mode { rollouts: 16 }));
        assert!(b.spend(Work::Mode { rollouts: 16 }));
        assert_eq!(b.spent(), (0, 32));
        assert!(!Unlimited.spend(Work::Mode { rollouts: u32::MAX }));
        let mut b = WorkBudget::new(u32::MAX, u32::MAX);
        b.spend(Work::Mode { rollouts: u32::MAX });
        assert!(b.spend(Work::Mode { rollouts: 1 }));
    }
}
