//! Dataset replay: one [`Scenario`] of a replay suite as an [`Environment`].
//!
//! The humans are the recorded agents, non-reactive: at step `t` (time `t·DT` after the
//! scenario's start) [`Environment::humans`] holds the agents tracked at that instant, at their
//! recorded positions (metres, the source's world frame), in the scenario's agent order. Their
//! velocity (m/s) is the backward finite difference `(p_t − p_{t−1})/DT` when the agent was
//! also tracked at `t−1`, else the forward difference `(p_{t+1} − p_t)/DT`, else zero (an agent
//! tracked at a single instant). The robot starts at rest at the recorded agent's start,
//! heading along its initial motion; the goal is where that agent was 80 steps later.

use super::Environment;
use crate::data::suite::{STEPS, Scenario, Suite};
use flowmppi_core::{DT, Human, RobotState, Vec2};

/// A replayed scenario, stepped in lock-step with the robot.
#[derive(Debug, Clone)]
pub struct ReplayEnv {
    scenario: Scenario,
    /// Current step, 0..=STEPS.
    t: usize,
    humans: Vec<Human>,
    /// `agent_index[i]` is the index in `scenario.agents` of `humans[i]`.
    agent_index: Vec<usize>,
}

fn v2(p: [f64; 2]) -> Vec2 {
    Vec2::new(p[0] as f32, p[1] as f32)
}

impl ReplayEnv {
    /// The environment at step 0 of scenario `i` of `suite`, or `None` past its end.
    pub fn of_suite(suite: &Suite, i: usize) -> Option<Self> {
        suite.scenarios.get(i).cloned().map(Self::new)
    }

    /// The environment at step 0 of `scenario`.
    pub fn new(scenario: Scenario) -> Self {
        let mut e = Self { scenario, t: 0, humans: Vec::new(), agent_index: Vec::new() };
        e.refresh();
        e
    }

    /// The scenario being replayed.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The current step (0 at the start, [`STEPS`] at the end).
    pub fn step_index(&self) -> usize {
        self.t
    }

    /// For each entry of [`Environment::humans`], its index in `scenario().agents` (for
    /// labels and ids).
    pub fn agent_indices(&self) -> &[usize] {
        &self.agent_index
    }

    fn refresh(&mut self) {
        self.humans.clear();
        self.agent_index.clear();
        let t = self.t;
        for (i, a) in self.scenario.agents.iter().enumerate() {
            let Some(p) = a.pos.get(t).copied().flatten() else { continue };
            let prev = t.checked_sub(1).and_then(|s| a.pos.get(s).copied().flatten());
            let next = a.pos.get(t + 1).copied().flatten();
            let vel = match (prev, next) {
                (Some(q), _) => [(p[0] - q[0]) / DT as f64, (p[1] - q[1]) / DT as f64],
                (None, Some(q)) => [(q[0] - p[0]) / DT as f64, (q[1] - p[1]) / DT as f64],
                (None, None) => [0.0, 0.0],
            };
            self.humans.push(Human::new(v2(p), v2(vel)));
            self.agent_index.push(i);
        }
    }
}

impl Environment for ReplayEnv {
    fn robot_start(&self) -> RobotState {
        RobotState::at_rest(v2(self.scenario.start), self.scenario.heading as f32)
    }

    fn goal(&self) -> Vec2 {
        v2(self.scenario.goal)
    }

    fn steps(&self) -> usize {
        STEPS
    }

    fn humans(&self) -> &[Human] {
        &self.humans
    }

    fn step(&mut self, _robot: &RobotState) {
        if self.t < STEPS {
            self.t += 1;
            self.refresh();
        }
    }
}
