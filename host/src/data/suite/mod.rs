//! Replay suites: fixed sets of recorded scenarios (UCY, SDD, any Social-GAN file) in which
//! one recorded pedestrian is replaced by the robot and everyone else replays their track.
//!
//! # Selection rule (README text)
//!
//! Every track is resampled to the absolute 10 Hz grid by linear interpolation, never across a
//! gap of more than 1 s (a longer gap splits the track). A *candidate* is a recorded
//! pedestrian and a start step `k0` that is a multiple of 10 (one candidate per agent and
//! second) such that the pedestrian is tracked without a gap over the 81 instants
//! `k0 … k0+80` (8 s). The robot starts there at rest, heading along the agent's initial motion
//! (direction to its first recorded position ≥ 0.1 m away), and its goal is the agent's
//! position 80 steps later. Every other agent replays its positions at those instants; an
//! agent whose track has a gap inside the window is dropped (as in the reference), one that
//! enters or leaves the view is present only while tracked. A candidate is kept when the
//! robot agent moves ≥ 2 m start-to-goal, ≥ 3 other agents come within 2 m of its recorded
//! path (the polyline) at some instant, and no agent is within 1 m of the robot's start at
//! step 0 (an episode should not begin inside or next to a collision). A robot must also be
//! able to finish it: the goal is at most 16 m from the start (2 m/s for 8 s,
//! [`SuiteRule::max_goal_distance`]) and the recorded agent never moves faster than 2.5 m/s
//! over a second ([`SuiteRule::max_agent_speed`]; faster "pedestrians" are mislabelled
//! cyclists); both were added on 2026-12-16, and 0 turns them off to rebuild older suites. The
//! `selection` line counts the candidates each condition drops. Optionally
//! ([`SuiteRule::min_path_clearance`], off by default) a candidate is also dropped when another
//! agent comes closer than that to the recorded agent at the same instant, i.e. when the
//! pedestrian the robot replaces would itself count as colliding. Optionally too
//! ([`SuiteRule::min_entry_clearance`], off by default) a candidate is dropped when another
//! agent enters the view during the window closer than that to the recorded path: it could
//! appear inside the robot, where no planner sees it coming. Candidates are sorted
//! by (source file in a fixed order, agent id, start step) and 300 are taken evenly spaced:
//! number `⌊i·C/300⌋` for `i = 0 … 299` of the `C` candidates, so each source contributes in
//! proportion to its candidates. No randomness is involved. UCY uses the Social-GAN files
//! (metres, 0.4 s rows) of zara01, zara02, students001 and students003: they are the vsp
//! splines linearly interpolated (0.1 mm median difference on zara01), already in metres and
//! in the benchmark's frame. SDD uses the raw annotations of every video whose scale certainty
//! is > 0 (hyang 13/14 are guesses and left out), boxes' centres in metres, `lost` rows
//! dropped, labels kept, so bicyclists, skaters, carts and cars replay too (the robot agent is
//! always a Pedestrian). The replay shows the planner each agent tracked at the current
//! instant with its backward-difference velocity (see [`crate::env::replay`]).
//!
//! # File format (text, version 1)
//!
//! ```text
//! flowmppi-suite 1
//! name <suite name>
//! rule <free text describing the rule>
//! selection <free text: robot windows considered, rejected per condition>
//! candidates <C>
//! scenarios <S>
//! # then S blocks (this comment line is not part of the file):
//! scenario <source> <robot_id> <k0> <start_x> <start_y> <heading> <goal_x> <goal_y> <n_agents>
//! path <x_0> <y_0> … <x_80> <y_80>
//! agent <id> <label> <x_0> <y_0> … <x_80> <y_80>      # n_agents lines; "- -" = not present
//! ```
//!
//! Positions are metres in the source's world frame with 4 decimals, the heading radians with
//! 6; `k0` is the grid index of step 0 (`t = k0 · 0.1 s` on the source's clock), `path` the
//! recorded robot agent's 81 positions. Reading a suite needs no raw data.
//!
//! The code: `rule` (the rule's parameters), `select` (building a suite from sources),
//! `format` (the file), `sources` (the UCY, SDD and Social-GAN inputs).

mod format;
mod rule;
mod select;
mod sources;
#[cfg(test)]
mod tests;

pub use format::{parse_suite, read_suite};
pub use rule::{SPEED_WINDOW_STEPS, SuiteRule};
pub use select::build_suite;
pub use sources::{UCY_FILES, build_sdd_suite, build_suite_from_sgan_file, build_ucy_suite, sdd_root, sdd_videos};

use super::{AgentLabel, Track};
use flowmppi_core::COLLISION_RADIUS_M as COLLISION_RADIUS;
use std::collections::BTreeMap;

/// Episode length, steps of 0.1 s (8 s); scenarios hold `STEPS + 1` instants.
pub const STEPS: usize = flowmppi_core::HORIZON;
/// Number of scenarios per suite in the reference protocol.
pub const SUITE_SIZE: usize = 300;

/// The tracks of one recording, the input of [`build_suite`].
#[derive(Debug, Clone)]
pub struct Source {
    /// Name written into scenarios (no whitespace; e.g. `"zara01"`, `"gates/video2"`).
    pub name: String,
    /// Its tracks, metres and seconds.
    pub tracks: Vec<Track>,
}

/// One replayed agent of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayAgent {
    /// Id in the source file.
    pub id: i64,
    /// Its label.
    pub label: AgentLabel,
    /// Position at steps 0..=80 (metres, world frame), `None` while not tracked.
    pub pos: Vec<Option<[f64; 2]>>,
}

/// One replay scenario: the robot's start and goal and the other agents' tracks.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The recording it comes from.
    pub source: String,
    /// Id of the recorded agent the robot replaces.
    pub robot_id: i64,
    /// Grid index of step 0 (`t = k0 · 0.1 s` on the source's clock).
    pub k0: i64,
    /// Robot start, metres.
    pub start: [f64; 2],
    /// Robot start heading, radians (initial motion of the recorded agent).
    pub heading: f64,
    /// Goal: the recorded agent's position at step 80, metres.
    pub goal: [f64; 2],
    /// The recorded agent's positions at steps 0..=80, metres.
    pub robot_path: Vec<[f64; 2]>,
    /// The other agents.
    pub agents: Vec<ReplayAgent>,
}

impl Scenario {
    /// The recorded robot agent's closest approach to any other agent at the same instant:
    /// `(distance in metres, step)`, the first step on ties; `None` when no other agent is
    /// ever present.
    pub fn path_clearance(&self) -> Option<(f64, usize)> {
        let mut best: Option<(f64, usize)> = None;
        for a in &self.agents {
            for (k, (p, q)) in self.robot_path.iter().zip(&a.pos).enumerate() {
                if let Some(q) = q {
                    let d = (p[0] - q[0]).hypot(p[1] - q[1]);
                    if best.is_none_or(|(b, bk)| d < b || (d == b && k < bk)) {
                        best = Some((d, k));
                    }
                }
            }
        }
        best
    }
}

/// A fixed set of scenarios.
#[derive(Debug, Clone, PartialEq)]
pub struct Suite {
    /// Suite name (`"ucy"`, `"sdd"`, a file stem).
    pub name: String,
    /// The rule it was built by (free text).
    pub rule: String,
    /// How the candidates were found: robot windows considered and rejected per condition
    /// (free text).
    pub selection: String,
    /// How many candidates the scenarios were picked from.
    pub candidates: usize,
    /// The scenarios.
    pub scenarios: Vec<Scenario>,
}

/// Sizes of a suite.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SuiteCounts {
    /// Scenarios.
    pub scenarios: usize,
    /// Candidates they were picked from.
    pub candidates: usize,
    /// Replayed agents summed over scenarios.
    pub agents: usize,
    /// Of which bicyclists ([`AgentLabel::Biker`]).
    pub bicyclists: usize,
    /// Scenarios with at least one bicyclist.
    pub scenarios_with_bicyclists: usize,
    /// Replayed agents per label, summed over scenarios.
    pub agents_by_label: BTreeMap<AgentLabel, usize>,
    /// Scenarios per source.
    pub scenarios_by_source: BTreeMap<String, usize>,
    /// Scenarios whose recorded robot agent itself comes closer than the collision radius
    /// ([`COLLISION_RADIUS`], 0.5 m) to another agent ([`Scenario::path_clearance`]).
    pub recorded_agent_collides: usize,
}

impl std::fmt::Display for SuiteCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} scenarios (from {} candidates), {} replayed agents ({} bicyclists; {} scenarios with one); \
             the recorded agent comes within {COLLISION_RADIUS} m of another in {} scenarios",
            self.scenarios,
            self.candidates,
            self.agents,
            self.bicyclists,
            self.scenarios_with_bicyclists,
            self.recorded_agent_collides
        )?;
        let l: Vec<String> = self.agents_by_label.iter().map(|(k, v)| format!("{k} {v}")).collect();
        let s: Vec<String> = self.scenarios_by_source.iter().map(|(k, v)| format!("{k} {v}")).collect();
        write!(f, "; agents by label: {}; scenarios by source: {}", l.join(", "), s.join(", "))
    }
}

impl Suite {
    /// Number of scenarios.
    pub fn len(&self) -> usize {
        self.scenarios.len()
    }

    /// `true` when the suite has no scenario.
    pub fn is_empty(&self) -> bool {
        self.scenarios.is_empty()
    }

    /// Counts of scenarios, agents and bicyclists.
    pub fn counts(&self) -> SuiteCounts {
        let mut c = SuiteCounts { scenarios: self.len(), candidates: self.candidates, ..Default::default() };
        for s in &self.scenarios {
            c.agents += s.agents.len();
            let bikes = s.agents.iter().filter(|a| a.label == AgentLabel::Biker).count();
            c.bicyclists += bikes;
            c.scenarios_with_bicyclists += usize::from(bikes > 0);
            for a in &s.agents {
                *c.agents_by_label.entry(a.label).or_default() += 1;
            }
            *c.scenarios_by_source.entry(s.source.clone()).or_default() += 1;
            c.recorded_agent_collides +=
                usize::from(s.path_clearance().is_some_and(|(d, _)| d < f64::from(COLLISION_RADIUS)));
        }
        c
    }
}
