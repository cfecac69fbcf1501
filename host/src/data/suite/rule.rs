//! The selection rule's parameters.

use super::STEPS;
use crate::data::{AgentLabel, resample};

/// The parameters of the selection rule (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct SuiteRule {
    /// Candidate start steps are the grid indices divisible by this.
    pub start_stride: i64,
    /// Minimum start-to-goal distance of the robot agent, metres.
    pub min_displacement: f64,
    /// "Near the path" distance, metres.
    pub near_dist: f64,
    /// Minimum number of other agents near the path.
    pub min_near_agents: usize,
    /// Minimum distance of every agent present at step 0 from the robot's start, metres.
    pub min_start_clearance: f64,
    /// Longest interpolated gap when resampling, seconds.
    pub max_gap: f64,
    /// Labels a robot agent may have.
    pub robot_labels: Vec<AgentLabel>,
    /// Minimum distance, metres, between the recorded robot agent and every other agent at
    /// every instant of the window ([`super::Scenario::path_clearance`]); 0 turns the condition off
    /// (the default, as in the committed suites). At the collision radius (0.5 m) it keeps
    /// only scenes that the recorded pedestrian itself got through without a collision.
    pub min_path_clearance: f64,
    /// Where in each stride of `C/n` candidates the pick falls, a fraction in [0, 1): number
    /// `⌊(i + f)·C/n⌋` is taken. 0 (the default, the committed suites) takes `⌊i·C/n⌋`; 0.5
    /// takes the candidates halfway between, a suite disjoint from the default one when
    /// `C ≥ 2n` (for tuning on scenes that the reported suite does not hold).
    pub pick_offset: f64,
    /// Largest start-to-goal distance, metres: a goal farther than the robot can travel in
    /// the 8 s episode is out of reach for every planner. The default 16 m is the robot's
    /// 2 m/s speed limit × 8 s; 0 turns the condition off (the suites committed before
    /// 2026-12-16 were built without it).
    pub max_goal_distance: f64,
    /// Largest speed of the recorded agent, m/s, averaged over any [`SPEED_WINDOW_STEPS`]
    /// steps (1 s) of the window: a faster "pedestrian" is a mislabelled cyclist or skater.
    /// The default 2.5 m/s is a brisk walk; 0 turns the condition off.
    pub max_agent_speed: f64,
    /// Smallest distance, metres, from the recorded agent's path (the polyline of its 81
    /// positions) at which another agent may enter the view during the window (its first
    /// tracked instant after step 0); 0 turns the condition off (the default, as in the
    /// committed suites). A replayed agent that enters next to the path can appear inside
    /// or beside the robot, where no causal planner sees it coming: a recording's agents
    /// enter at the edge of the camera's view, often where a recorded pedestrian leaves it,
    /// which is where the robot's goal is. 1 m is [`SuiteRule::min_start_clearance`]'s
    /// distance, the same condition for the instants after the start.
    pub min_entry_clearance: f64,
}

/// The interval [`SuiteRule::max_agent_speed`] averages over, steps of 0.1 s (1 s).
pub const SPEED_WINDOW_STEPS: usize = 10;

impl Default for SuiteRule {
    fn default() -> Self {
        Self {
            start_stride: 10,
            min_displacement: 2.0,
            near_dist: 2.0,
            min_near_agents: 3,
            min_start_clearance: 1.0,
            max_gap: resample::MAX_GAP,
            robot_labels: vec![AgentLabel::Pedestrian],
            min_path_clearance: 0.0,
            pick_offset: 0.0,
            max_goal_distance: 16.0,
            max_agent_speed: 2.5,
            min_entry_clearance: 0.0,
        }
    }
}

impl SuiteRule {
    /// One-line description written into the suite file.
    ///
    /// The path- and entry-clearance conditions are named only when they are on, so suites
    /// built without them keep their text.
    pub fn describe(&self) -> String {
        let mut clearance = if self.min_path_clearance > 0.0 {
            format!(" min_path_clearance={}m", self.min_path_clearance)
        } else {
            String::new()
        };
        if self.min_entry_clearance > 0.0 {
            clearance.push_str(&format!(" min_entry_clearance={}m", self.min_entry_clearance));
        }
        if self.pick_offset > 0.0 {
            clearance.push_str(&format!(" pick_offset={}", self.pick_offset));
        }
        if self.max_goal_distance > 0.0 {
            clearance.push_str(&format!(" max_goal_distance={}m", self.max_goal_distance));
        }
        if self.max_agent_speed > 0.0 {
            clearance.push_str(&format!(" max_agent_speed={}m/s_over_1s", self.max_agent_speed));
        }
        format!(
            "dt=0.1 steps={STEPS} start_stride={} max_gap={}s min_displacement={}m near={}m min_near_agents={} \
             min_start_clearance={}m{clearance} robot_labels={} gap_agents=dropped pick=evenly_spaced",
            self.start_stride,
            self.max_gap,
            self.min_displacement,
            self.near_dist,
            self.min_near_agents,
            self.min_start_clearance,
            self.robot_labels.iter().map(|l| l.name()).collect::<Vec<_>>().join(",")
        )
    }
}
