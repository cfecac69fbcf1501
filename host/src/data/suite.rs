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
//! pedestrian the robot replaces would itself count as colliding. Candidates are sorted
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

use super::resample::{self, Piece};
use super::windows::initial_heading;
use super::{AgentLabel, Track, sdd, sgan, text};
use anyhow::{Context, Result, bail, ensure};
use flowmppi_core::COLLISION_RADIUS_M as COLLISION_RADIUS;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Episode length, steps of 0.1 s (8 s); scenarios hold `STEPS + 1` instants.
pub const STEPS: usize = flowmppi_core::HORIZON;
/// Number of scenarios per suite in the reference protocol.
pub const SUITE_SIZE: usize = 300;
/// The UCY scenes of the UCY suite, Social-GAN files under `ucy/sgan/all_data/`.
pub const UCY_FILES: [&str; 4] = ["crowds_zara01.txt", "crowds_zara02.txt", "students001.txt", "students003.txt"];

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
    /// every instant of the window ([`Scenario::path_clearance`]); 0 turns the condition off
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
        }
    }
}

impl SuiteRule {
    /// One-line description written into the suite file.
    ///
    /// The path-clearance condition is named only when it is on, so suites built without it
    /// keep their text.
    pub fn describe(&self) -> String {
        let mut clearance = if self.min_path_clearance > 0.0 {
            format!(" min_path_clearance={}m", self.min_path_clearance)
        } else {
            String::new()
        };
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

    /// The suite file's text (see the module docs).
    pub fn to_text(&self) -> String {
        let mut o = String::new();
        let clean = |s: &str| s.split_whitespace().collect::<Vec<_>>().join("_");
        let _ = writeln!(o, "flowmppi-suite 1");
        let _ = writeln!(o, "name {}", clean(&self.name));
        let _ = writeln!(o, "rule {}", self.rule.replace(['\n', '\r'], " "));
        let _ = writeln!(o, "selection {}", self.selection.replace(['\n', '\r'], " "));
        let _ = writeln!(o, "candidates {}", self.candidates);
        let _ = writeln!(o, "scenarios {}", self.scenarios.len());
        for s in &self.scenarios {
            let _ = writeln!(
                o,
                "scenario {} {} {} {:.4} {:.4} {:.6} {:.4} {:.4} {}",
                clean(&s.source),
                s.robot_id,
                s.k0,
                s.start[0],
                s.start[1],
                s.heading,
                s.goal[0],
                s.goal[1],
                s.agents.len()
            );
            o.push_str("path");
            for p in &s.robot_path {
                let _ = write!(o, " {:.4} {:.4}", p[0], p[1]);
            }
            o.push('\n');
            for a in &s.agents {
                let _ = write!(o, "agent {} {}", a.id, a.label);
                for p in &a.pos {
                    match p {
                        Some(p) => {
                            let _ = write!(o, " {:.4} {:.4}", p[0], p[1]);
                        }
                        None => o.push_str(" - -"),
                    }
                }
                o.push('\n');
            }
        }
        o
    }

    /// Writes the suite file to `path` (via a temporary file renamed into place).
    pub fn write(&self, path: &Path) -> Result<()> {
        crate::output::write_atomic(path, self.to_text().as_bytes())
    }
}

/// Reads a suite file written by [`Suite::write`].
pub fn read_suite(path: &Path) -> Result<Suite> {
    let s = text::read(path)?;
    parse_suite(path, &s)
}

/// [`read_suite`] on text already read; `path` names the file in errors.
pub fn parse_suite(path: &Path, s: &str) -> Result<Suite> {
    let d = path.display();
    let mut it = text::lines(s);
    let mut next = |what: &str| -> Result<(usize, &str)> {
        it.next().ok_or_else(|| anyhow::anyhow!("{d}: file ends before {what}"))
    };
    let (ln, l) = next("the header")?;
    ensure!(l.trim() == "flowmppi-suite 1", "{d}:{ln}: not a flowmppi suite file (version 1): {l:?}");
    let field = |(ln, l): (usize, &str), key: &str| -> Result<String> {
        match l.split_once(' ') {
            Some((k, v)) if k == key => Ok(v.trim().to_string()),
            _ if l.trim() == key => Ok(String::new()),
            _ => bail!("{d}:{ln}: expected `{key} …`, found {l:?}"),
        }
    };
    let name = field(next("name")?, "name")?;
    let rule = field(next("rule")?, "rule")?;
    let selection = field(next("selection")?, "selection")?;
    let cl = next("candidates")?;
    let candidates = text::int(path, cl.0, 2, &field(cl, "candidates")?)?;
    let sl = next("scenarios")?;
    let n = text::int(path, sl.0, 2, &field(sl, "scenarios")?)?;
    ensure!(candidates >= 0 && n >= 0, "{d}:{}: negative count", sl.0);
    let coord = |ln: usize, c: usize, x: &str, y: &str| -> Result<Option<[f64; 2]>> {
        if x == "-" && y == "-" {
            return Ok(None);
        }
        Ok(Some([text::num(path, ln, c, x)?, text::num(path, ln, c + 1, y)?]))
    };
    let mut scenarios = Vec::with_capacity(n.min(100_000) as usize);
    for k in 0..n {
        let (ln, l) = next(&format!("scenario {k}"))?;
        let t = text::tokens(path, ln, l, 10, false)?;
        ensure!(t[0] == "scenario", "{d}:{ln}: expected `scenario …`, found {l:?}");
        let source = t[1].to_string();
        let robot_id = text::int(path, ln, 3, t[2])?;
        let k0 = text::int(path, ln, 4, t[3])?;
        let f = |c: usize| text::num(path, ln, c + 1, t[c]);
        let (start, heading, goal) = ([f(4)?, f(5)?], f(6)?, [f(7)?, f(8)?]);
        let n_agents = text::int(path, ln, 10, t[9])?;
        ensure!(n_agents >= 0, "{d}:{ln}: negative agent count");
        let (ln, l) = next(&format!("the path of scenario {k}"))?;
        let t = text::tokens(path, ln, l, 1 + 2 * (STEPS + 1), false)?;
        ensure!(t[0] == "path", "{d}:{ln}: expected `path …`, found {l:?}");
        let mut robot_path = Vec::with_capacity(STEPS + 1);
        for i in 0..=STEPS {
            let Some(p) = coord(ln, 2 + 2 * i, t[1 + 2 * i], t[2 + 2 * i])? else {
                bail!("{d}:{ln}: the robot path has no position at step {i}")
            };
            robot_path.push(p);
        }
        let mut agents = Vec::with_capacity(n_agents as usize);
        for j in 0..n_agents {
            let (ln, l) = next(&format!("agent {j} of scenario {k}"))?;
            let t = text::tokens(path, ln, l, 3 + 2 * (STEPS + 1), false)?;
            ensure!(t[0] == "agent", "{d}:{ln}: expected `agent …`, found {l:?}");
            let id = text::int(path, ln, 2, t[1])?;
            let Some(label) = AgentLabel::from_name(t[2]) else { bail!("{d}:{ln}: unknown label {:?}", t[2]) };
            let mut pos = Vec::with_capacity(STEPS + 1);
            for i in 0..=STEPS {
                pos.push(coord(ln, 4 + 2 * i, t[3 + 2 * i], t[4 + 2 * i])?);
            }
            agents.push(ReplayAgent { id, label, pos });
        }
        scenarios.push(Scenario { source, robot_id, k0, start, heading, goal, robot_path, agents });
    }
    if let Some((ln, l)) = it.next() {
        bail!("{d}:{ln}: unexpected line after {n} scenarios: {l:?}");
    }
    Ok(Suite { name, rule, selection, candidates: candidates as usize, scenarios })
}

/// Rounds to 0.1 mm so that a built suite equals the suite read back from its file.
fn q4(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

fn q6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// Distance from `p` to the polyline `path`, metres.
fn dist_to_polyline(p: [f64; 2], path: &[[f64; 2]]) -> f64 {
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
fn max_speed(path: &[[f64; 2]], window: usize) -> f64 {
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
    let mut rejected = [0usize; 7];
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

/// The UCY suite: [`UCY_FILES`] under `data_dir/ucy/sgan/all_data/` (0.4 s per row).
pub fn build_ucy_suite(data_dir: &Path, n: usize, rule: &SuiteRule) -> Result<Suite> {
    let mut sources = Vec::new();
    for f in UCY_FILES {
        let path = data_dir.join("ucy/sgan/all_data").join(f);
        let tracks = sgan::load_sgan(&path, sgan::SECONDS_PER_FRAME)?;
        let name = f.trim_end_matches(".txt").trim_start_matches("crowds_").to_string();
        sources.push(Source { name, tracks });
    }
    Ok(build_suite("ucy", &sources, n, rule))
}

/// The SDD directory under `data_dir`: `data_dir/sdd` in a layout like `shared/data`, or
/// `data_dir` itself when it holds `estimated_scales.yaml` (a directory laid out like
/// `shared/data/sdd`: `annotations/<scene>/<video>/annotations.txt` and the scales).
///
/// # Errors
/// Neither layout is there.
pub fn sdd_root(data_dir: &Path) -> Result<std::path::PathBuf> {
    for dir in [data_dir.join("sdd"), data_dir.to_path_buf()] {
        if dir.join("estimated_scales.yaml").is_file() {
            return Ok(dir);
        }
    }
    bail!(
        "{}: no SDD data: expected estimated_scales.yaml and annotations/<scene>/<video>/annotations.txt there \
         or in its sdd/ subdirectory",
        data_dir.display()
    )
}

/// The SDD raw videos a suite uses: every `annotations/<scene>/<video>/annotations.txt`
/// of [`sdd_root`] whose `estimated_scales.yaml` entry has certainty > 0, in (scene, video
/// number) order, with their scales.
pub fn sdd_videos(data_dir: &Path) -> Result<Vec<(String, std::path::PathBuf, sdd::Scale)>> {
    let sdd_dir = sdd_root(data_dir)?;
    let scales = sdd::read_scales(&sdd_dir.join("estimated_scales.yaml"))?;
    let root = sdd_dir.join("annotations");
    let mut out = Vec::new();
    let mut scenes: Vec<_> = std::fs::read_dir(&root)
        .with_context(|| format!("listing {}", root.display()))?
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    scenes.sort();
    for scene in scenes {
        let dir = root.join(&scene);
        let mut videos: Vec<(u32, String)> = std::fs::read_dir(&dir)
            .with_context(|| format!("listing {}", dir.display()))?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter_map(|v| v.strip_prefix("video").and_then(|k| k.parse().ok()).map(|k| (k, v.clone())))
            .collect();
        videos.sort();
        for (_, video) in videos {
            let file = dir.join(&video).join("annotations.txt");
            if !file.is_file() {
                continue;
            }
            let Some(scale) = scales.get(&(scene.clone(), video.clone())) else {
                bail!("{}: no scale for {scene}/{video} in estimated_scales.yaml", file.display())
            };
            if scale.certainty > 0.0 {
                out.push((format!("{scene}/{video}"), file, *scale));
            }
        }
    }
    Ok(out)
}

/// The SDD suite from the raw annotations ([`sdd_videos`]).
pub fn build_sdd_suite(data_dir: &Path, n: usize, rule: &SuiteRule) -> Result<Suite> {
    let mut sources = Vec::new();
    for (name, file, scale) in sdd_videos(data_dir)? {
        let tracks = sdd::load_annotations(&file, scale.metres_per_pixel)?;
        sources.push(Source { name, tracks });
    }
    ensure!(!sources.is_empty(), "no SDD annotation files under {}", sdd_root(data_dir)?.join("annotations").display());
    Ok(build_suite("sdd", &sources, n, rule))
}

/// A suite of (at most) `n` scenarios from one Social-GAN format file, by the same rule, with
/// the physically right timing ([`sgan::seconds_per_frame_for`]: 0.4 s per row, or 0.667 s
/// for `biwi_eth*`). The suite and its source are named after the file stem.
pub fn build_suite_from_sgan_file(path: &Path, n: usize, rule: &SuiteRule) -> Result<Suite> {
    let tracks = sgan::load_sgan(path, sgan::seconds_per_frame_for(path))?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "replay".into());
    let name: String = stem.split_whitespace().collect::<Vec<_>>().join("_");
    let suite = build_suite(&name, &[Source { name: name.clone(), tracks }], n, rule);
    ensure!(!suite.is_empty(), "{}: no scenario passes the selection rule", path.display());
    Ok(suite)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walker(id: i64, from: [f64; 2], vel: [f64; 2], t0: f64, t1: f64) -> Track {
        let n = ((t1 - t0) / 0.4).round() as usize;
        let samples = (0..=n)
            .map(|i| {
                let t = t0 + 0.4 * i as f64;
                (t, [from[0] + vel[0] * (t - t0), from[1] + vel[1] * (t - t0)])
            })
            .collect();
        Track { id, label: AgentLabel::Pedestrian, samples }
    }

    fn crossing_source() -> Source {
        // Robot agent 1 walks along +x; 2, 3 and 4 cross its path; 5 is far away; 6 has a gap.
        let mut tracks = vec![
            walker(1, [0.0, 0.0], [1.0, 0.0], 0.0, 12.0),
            walker(2, [4.0, -5.0], [0.0, 1.0], 0.0, 12.0),
            walker(3, [6.0, 5.0], [0.0, -1.0], 0.0, 12.0),
            walker(4, [2.0, 3.0], [0.0, -0.5], 2.0, 8.0),
            walker(5, [50.0, 50.0], [0.0, 1.0], 0.0, 12.0),
        ];
        let mut gap = walker(6, [3.0, 1.5], [0.1, 0.0], 0.0, 12.0);
        gap.samples.retain(|(t, _)| !(3.0..5.0).contains(t));
        tracks.push(gap);
        Source { name: "synthetic".into(), tracks }
    }

    #[test]
    fn selection_rule_on_synthetic_crossing() {
        let s = build_suite("t", &[crossing_source()], 300, &SuiteRule::default());
        // Robot candidates: every walker with ≥ 2 m displacement whose window fits; agent 1
        // (starts 0, 10, 20, 30, 40 all fit 12 s) gets ≥ 3 near agents only while 2, 3, 4 are
        // ahead of it.
        assert!(!s.is_empty());
        let first = s.scenarios.iter().find(|x| x.robot_id == 1).expect("agent 1 is a robot candidate");
        assert_eq!(first.k0, 0);
        assert_eq!(first.start, [0.0, 0.0]);
        assert_eq!(first.goal, [8.0, 0.0]);
        assert!(first.heading.abs() < 1e-9);
        assert!(first.agents.iter().all(|a| a.id != 6), "agent 6 has a gap in the window: dropped");
        let a4 = first.agents.iter().find(|a| a.id == 4).expect("agent 4 present");
        assert!(a4.pos[19].is_none() && a4.pos[20].is_some() && a4.pos[80].is_some());
        // Written and read back, the suite is identical.
        let p = text::temp_file("suite_rt", "s.suite", b"");
        s.write(&p).unwrap();
        assert_eq!(read_suite(&p).unwrap(), s);
    }

    #[test]
    fn unreachable_goals_and_fast_agents_are_dropped_and_counted() {
        // Agent 1 as before; 8 runs at 2.4 m/s (walking pace, but 19.2 m in 8 s: out of reach
        // at 2 m/s); 9 rides at 3 m/s for one second in the middle of a slow walk.
        let mut src = crossing_source();
        src.tracks.push(walker(8, [0.0, -1.5], [2.4, 0.0], 0.0, 12.0));
        let mut bike = walker(9, [0.0, 1.5], [0.5, 0.0], 0.0, 12.0);
        for (t, p) in &mut bike.samples {
            p[0] = 0.5 * *t + 2.5 * (*t - 4.0).clamp(0.0, 1.2);
        }
        src.tracks.push(bike);
        let s = build_suite("t", std::slice::from_ref(&src), 300, &SuiteRule::default());
        assert!(s.scenarios.iter().all(|x| x.robot_id != 8 && x.robot_id != 9), "both dropped");
        assert!(s.scenarios.iter().any(|x| x.robot_id == 1));
        let count = |key: &str| -> usize {
            let v = s.selection.split_whitespace().find_map(|w| w.strip_prefix(key)).unwrap_or_else(|| panic!("{key}"));
            v.parse().unwrap()
        };
        assert!(count("rejected_goal_distance=") >= 1, "{}", s.selection);
        assert!(count("rejected_agent_speed=") >= 1, "{}", s.selection);
        assert!(s.rule.contains("max_goal_distance=16m") && s.rule.contains("max_agent_speed=2.5m/s"), "{}", s.rule);
        // Off, both come back, and the rule text is the one of the older suites.
        let off = SuiteRule { max_goal_distance: 0.0, max_agent_speed: 0.0, ..SuiteRule::default() };
        let old = build_suite("t", &[src], 300, &off);
        assert!(old.scenarios.iter().any(|x| x.robot_id == 8) && old.scenarios.iter().any(|x| x.robot_id == 9));
        assert!(!old.rule.contains("max_goal") && !old.selection.contains("rejected_goal"), "{}", old.rule);
        assert!((max_speed(&[[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]], 2) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn start_clearance_and_picking() {
        let mut src = crossing_source();
        // A companion 0.6 m beside agent 1 the whole time: every scenario of agent 1 is out.
        src.tracks.push(walker(7, [0.0, 0.6], [1.0, 0.0], 0.0, 12.0));
        let s = build_suite("t", &[src], 300, &SuiteRule::default());
        assert!(s.scenarios.iter().all(|x| x.robot_id != 1 && x.robot_id != 7));
        // Even spacing picks ⌊i·C/n⌋.
        let all = build_suite("t", &[crossing_source()], 1000, &SuiteRule::default());
        let two = build_suite("t", &[crossing_source()], 2, &SuiteRule::default());
        assert_eq!(two.len(), 2.min(all.len()));
        assert_eq!(two.scenarios[0], all.scenarios[0]);
        if all.len() >= 2 {
            assert_eq!(two.scenarios[1], all.scenarios[all.len() / 2]);
        }
        // An offset of one half picks the candidates halfway between.
        let half = SuiteRule { pick_offset: 0.5, ..SuiteRule::default() };
        let shifted = build_suite("t", &[crossing_source()], 2, &half);
        assert!(all.len() >= 4, "{} candidates", all.len());
        assert_eq!(shifted.scenarios[0], all.scenarios[all.len() / 4]);
        assert_eq!(shifted.scenarios[1], all.scenarios[3 * all.len() / 4]);
        assert!(shifted.rule.contains("pick_offset=0.5") && !two.rule.contains("pick_offset"));
    }

    #[test]
    fn path_clearance_rule() {
        // A companion 0.4 m beside agent 1 from t = 2 s on (not at the start, so the start
        // clearance keeps agent 1's scenarios): the recorded agent itself would collide.
        let mut src = crossing_source();
        src.tracks.push(walker(7, [2.0, 0.4], [1.0, 0.0], 2.0, 12.0));
        let off = build_suite("t", std::slice::from_ref(&src), 300, &SuiteRule::default());
        let with_1: Vec<&Scenario> = off.scenarios.iter().filter(|x| x.robot_id == 1).collect();
        assert!(!with_1.is_empty(), "off by default: agent 1's scenarios stay");
        let (d, k) = with_1[0].path_clearance().unwrap();
        assert!((d - 0.4).abs() < 1e-3 && k == 20, "closest approach {d} m at step {k}");
        assert!(off.counts().recorded_agent_collides >= with_1.len());
        assert!(!off.rule.contains("path_clearance") && !off.selection.contains("path_clearance"));
        let rule = SuiteRule { min_path_clearance: 0.5, ..SuiteRule::default() };
        let on = build_suite("t", &[src], 300, &rule);
        assert!(on.scenarios.iter().all(|x| x.robot_id != 1 && x.robot_id != 7), "agent 1 and 7 are out");
        assert!(on.scenarios.iter().all(|x| x.path_clearance().is_none_or(|(d, _)| d >= 0.5)));
        assert_eq!(on.counts().recorded_agent_collides, 0);
        assert!(on.rule.contains("min_path_clearance=0.5m"), "{}", on.rule);
        assert!(on.selection.contains("rejected_path_clearance="), "{}", on.selection);
        assert!(!on.is_empty(), "the other walkers still make scenarios");
    }

    #[test]
    fn malformed_suite_file() {
        let s = build_suite("t", &[crossing_source()], 3, &SuiteRule::default());
        let txt = s.to_text();
        let bad = txt.replacen("agent 2 Pedestrian", "agent 2 Unicorn", 1);
        let p = text::temp_file("suite_bad", "s.suite", bad.as_bytes());
        let e = format!("{:#}", read_suite(&p).unwrap_err());
        assert!(e.contains("s.suite:") && e.contains("Unicorn"), "{e}");
        let p = text::temp_file("suite_trunc", "s.suite", &txt.as_bytes()[..txt.len() / 2]);
        assert!(read_suite(&p).is_err());
    }

    #[test]
    fn polyline_distance() {
        let path = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]];
        assert!((dist_to_polyline([2.0, 1.5], &path) - 1.5).abs() < 1e-12);
        assert!((dist_to_polyline([5.0, 2.0], &path) - 1.0).abs() < 1e-12);
        assert!((dist_to_polyline([-3.0, 4.0], &path) - 5.0).abs() < 1e-12);
    }
}
