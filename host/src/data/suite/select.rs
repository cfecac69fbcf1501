//! Building a suite: candidates from every source by the rule, then evenly spaced picks.

use super::{ReplayAgent, SPEED_WINDOW_STEPS, STEPS, Scenario, Source, Suite, SuiteRule};
use crate::data::resample::{self, Piece};
use crate::data::windows::initial_heading;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Rounds to 0.1 mm so that a built suite equals the suite read back from its file.
fn q4(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

fn q6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// Distance from `p` to the polyline `path`, metres.
pub(super) fn dist_to_polyline(p: [f64; 2], path: &[[f64; 2]]) -> f64 {
    let mut best = f64::INFINITY;
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let ab = [b[0] - a[0], b[1] - a[1]];
        let ap = [p[0] - a[0], p[1] - a[1]];
        let l2 = ab[0] * ab[0] + ab[1] * ab[1];
        let s = if l2 > 0.0 { ((ap[0] * ab[0] + ap[1] * ab[1]) / l2).clamp(0.0, 1.0) } else { 0.0 };
        let d = (ap[0] - s * ab[0]).hypot(ap[1] - s * ab[1]);
        best = best.min(d);
    }
    if path.len() == 1 {
        best = (p[0] - path[0][0]).hypot(p[1] - path[0][1]);
    }
    best
}

/// The largest speed along `path` (positions 0.1 s apart) averaged over `window` steps, m/s.
pub(super) fn max_speed(path: &[[f64; 2]], window: usize) -> f64 {
    let w = window.max(1);
    path.windows(w + 1)
        .map(|s| (s[w][0] - s[0][0]).hypot(s[w][1] - s[0][1]) / (w as f64 * resample::DT))
        .fold(0.0, f64::max)
}

/// Why a robot window is not a candidate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Reject {
    /// The robot agent is not tracked over the whole window (cannot happen for the windows
    /// [`Prepared::candidate_starts`] lists).
    Gap = 0,
    /// It moves less than `min_displacement`.
    Displacement = 1,
    /// Another agent is within `min_start_clearance` of the start at step 0.
    Clearance = 2,
    /// Fewer than `min_near_agents` agents come near its path.
    NotInteractive = 3,
    /// Another agent comes within `min_path_clearance` of the recorded agent.
    PathClearance = 4,
    /// The goal is farther than `max_goal_distance` from the start.
    GoalDistance = 5,
    /// The recorded agent moves faster than `max_agent_speed` over some second.
    AgentSpeed = 6,
    /// Another agent enters the view within `min_entry_clearance` of the recorded path.
    EntryClearance = 7,
}

/// One recording resampled, with its pieces grouped by agent id.
struct Prepared<'a> {
    name: &'a str,
    pieces: Vec<Piece>,
    /// Agent id → indices into `pieces`, in time order.
    by_id: BTreeMap<i64, Vec<usize>>,
}

impl<'a> Prepared<'a> {
    fn new(src: &'a Source, rule: &SuiteRule) -> Self {
        let pieces = resample::resample_all(&src.tracks, resample::DT, rule.max_gap);
        let mut by_id: BTreeMap<i64, Vec<usize>> = BTreeMap::new();
        for (i, p) in pieces.iter().enumerate() {
            by_id.entry(p.id).or_default().push(i);
        }
        Self { name: &src.name, pieces, by_id }
    }

    /// The scenario with the robot on piece `pi` from grid index `k0`, if it passes the rule.
    fn scenario(&self, pi: usize, k0: i64, rule: &SuiteRule) -> Result<Scenario, Reject> {
        let rp = &self.pieces[pi];
        let k1 = k0 + STEPS as i64;
        let robot_path: Vec<[f64; 2]> =
            (k0..=k1).map(|k| rp.at(k).map(|p| [q4(p[0]), q4(p[1])])).collect::<Option<_>>().ok_or(Reject::Gap)?;
        let (start, goal) = (robot_path[0], robot_path[STEPS]);
        let displacement = (goal[0] - start[0]).hypot(goal[1] - start[1]);
        if displacement < rule.min_displacement {
            return Err(Reject::Displacement);
        }
        if rule.max_goal_distance > 0.0 && displacement > rule.max_goal_distance {
            return Err(Reject::GoalDistance);
        }
        if rule.max_agent_speed > 0.0 && max_speed(&robot_path, SPEED_WINDOW_STEPS) > rule.max_agent_speed {
            return Err(Reject::AgentSpeed);
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &robot_path {
            for c in 0..2 {
                lo[c] = lo[c].min(p[c] - rule.near_dist);
                hi[c] = hi[c].max(p[c] + rule.near_dist);
            }
        }
        let mut agents = Vec::new();
        let mut near = 0;
        for (&id, idx) in &self.by_id {
            if id == rp.id {
                continue;
            }
            let overlapping: Vec<&Piece> =
                idx.iter().map(|&i| &self.pieces[i]).filter(|p| p.k0 <= k1 && p.k_end() > k0).collect();
            let piece = match overlapping.as_slice() {
                [] => continue,
                [p] => *p,
                _ => continue, // a gap inside the window: dropped
            };
            let pos: Vec<Option<[f64; 2]>> = (k0..=k1).map(|k| piece.at(k).map(|p| [q4(p[0]), q4(p[1])])).collect();
            if let Some(p) = pos[0]
                && (p[0] - start[0]).hypot(p[1] - start[1]) < rule.min_start_clearance
            {
                return Err(Reject::Clearance);
            }
            // The piece has no gap in the window, so it enters at most once: at its first
            // tracked instant, when that is after step 0.
            if rule.min_entry_clearance > 0.0
                && let Some(k) = pos.iter().position(Option::is_some).filter(|&k| k > 0)
                && let Some(p) = pos[k]
                && dist_to_polyline(p, &robot_path) < rule.min_entry_clearance
            {
                return Err(Reject::EntryClearance);
            }
            let is_near = pos.iter().flatten().any(|p| {
                p[0] >= lo[0]
                    && p[0] <= hi[0]
                    && p[1] >= lo[1]
                    && p[1] <= hi[1]
                    && dist_to_polyline(*p, &robot_path) <= rule.near_dist
            });
            near += usize::from(is_near);
            agents.push(ReplayAgent { id, label: piece.label, pos });
        }
        if near < rule.min_near_agents {
            return Err(Reject::NotInteractive);
        }
        let heading = q6(initial_heading(&robot_path, 0.1).unwrap_or(0.0));
        let s =
            Scenario { source: self.name.to_string(), robot_id: rp.id, k0, start, heading, goal, robot_path, agents };
        if rule.min_path_clearance > 0.0 && s.path_clearance().is_some_and(|(d, _)| d < rule.min_path_clearance) {
            return Err(Reject::PathClearance);
        }
        Ok(s)
    }

    /// All `(piece, k0)` robot candidates, in (agent id, start) order.
    fn candidate_starts(&self, rule: &SuiteRule) -> Vec<(usize, i64)> {
        let mut out = Vec::new();
        let stride = rule.start_stride.max(1);
        for idx in self.by_id.values() {
            for &pi in idx {
                let p = &self.pieces[pi];
                if !rule.robot_labels.contains(&p.label) {
                    continue;
                }
                let first = p.k0 + (stride - p.k0.rem_euclid(stride)) % stride;
                let mut k0 = first;
                while k0 + (STEPS as i64) < p.k_end() {
                    out.push((pi, k0));
                    k0 += stride;
                }
            }
        }
        out
    }
}

/// Builds a suite of (at most) `n` scenarios from `sources` by `rule` (see the module docs).
pub fn build_suite(name: &str, sources: &[Source], n: usize, rule: &SuiteRule) -> Suite {
    let prepared: Vec<Prepared> = sources.iter().map(|s| Prepared::new(s, rule)).collect();
    let mut candidates: Vec<(usize, usize, i64)> = Vec::new();
    let mut rejected = [0usize; 8];
    let mut windows = 0;
    for (si, p) in prepared.iter().enumerate() {
        for (pi, k0) in p.candidate_starts(rule) {
            windows += 1;
            match p.scenario(pi, k0, rule) {
                Ok(_) => candidates.push((si, pi, k0)),
                Err(r) => rejected[r as usize] += 1,
            }
        }
    }
    let c = candidates.len();
    let f = rule.pick_offset;
    let picks: Vec<usize> = if c <= n {
        (0..c).collect()
    } else if f > 0.0 {
        (0..n).map(|i| (((i as f64 + f) * c as f64 / n as f64).floor() as usize).min(c - 1)).collect()
    } else {
        (0..n).map(|i| i * c / n).collect()
    };
    let scenarios = picks
        .into_iter()
        .filter_map(|i| {
            let (si, pi, k0) = candidates[i];
            prepared[si].scenario(pi, k0, rule).ok()
        })
        .collect();
    let mut path_clearance = if rule.min_path_clearance > 0.0 {
        format!(" rejected_path_clearance={}", rejected[Reject::PathClearance as usize])
    } else {
        String::new()
    };
    if rule.min_entry_clearance > 0.0 {
        let _ = write!(path_clearance, " rejected_entry_clearance={}", rejected[Reject::EntryClearance as usize]);
    }
    if rule.max_goal_distance > 0.0 {
        let _ = write!(path_clearance, " rejected_goal_distance={}", rejected[Reject::GoalDistance as usize]);
    }
    if rule.max_agent_speed > 0.0 {
        let _ = write!(path_clearance, " rejected_agent_speed={}", rejected[Reject::AgentSpeed as usize]);
    }
    let selection = format!(
        "robot_windows={windows} rejected_displacement={} rejected_start_clearance={} rejected_not_interactive={}\
         {path_clearance} candidates={c} picked={}",
        rejected[Reject::Displacement as usize],
        rejected[Reject::Clearance as usize],
        rejected[Reject::NotInteractive as usize],
        c.min(n)
    );
    Suite { name: name.to_string(), rule: rule.describe(), selection, candidates: c, scenarios }
}
