//! Dataset replay: one [`Scenario`] of a replay suite as an [`Environment`].
//!
//! The humans are the recorded agents, non-reactive: at step `t` (time `t·DT` after the
//! scenario's start) [`Environment::humans`] holds the agents tracked at that instant, at their
//! recorded positions (metres, the source's world frame), in the scenario's agent order. Their
//! velocity (m/s) is the backward finite difference `(p_t − p_{t−1})/DT` when the agent was
//! also tracked at `t−1`, else the forward difference `(p_{t+1} − p_t)/DT`, else zero (an agent
//! tracked at a single instant). With a [velocity window](ReplayEnv::with_velocity_window) of
//! `w` steps the backward difference spans the agent's last `j ≤ w` steps of unbroken track,
//! `(p_t − p_{t−j})/(j·DT)`, as a tracker that smooths over `w·DT` seconds would; `w = 1` is the
//! default above. The robot starts at rest at the recorded agent's start,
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
    /// Steps the backward velocity difference spans at most (≥ 1).
    velocity_window: usize,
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
        Self::with_velocity_window(scenario, 1)
    }

    /// The environment at step 0 of `scenario`, the observed velocities differenced over up to
    /// `window` steps of each agent's unbroken track (`window · DT` seconds; 0 counts as 1).
    pub fn with_velocity_window(scenario: Scenario, window: usize) -> Self {
        let velocity_window = window.max(1);
        let mut e = Self { scenario, t: 0, humans: Vec::new(), agent_index: Vec::new(), velocity_window };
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
            // The earliest position of the unbroken track within the window, and its distance
            // in steps.
            let mut prev = None;
            for j in 1..=self.velocity_window.min(t) {
                match a.pos.get(t - j).copied().flatten() {
                    Some(q) => prev = Some((q, j)),
                    None => break,
                }
            }
            let next = a.pos.get(t + 1).copied().flatten();
            let vel = match (prev, next) {
                (Some((q, j)), _) => {
                    let span = j as f64 * DT as f64;
                    [(p[0] - q[0]) / span, (p[1] - q[1]) / span]
                }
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
