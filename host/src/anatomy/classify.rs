//! What went wrong in one episode: the facts of its first collision, and why it ended far
//! from the goal. Pure functions of a recorded [`Trajectory`] (world frame, metres, seconds).

use crate::eval::runner::{PlanSnapshot, Trajectory};
use flowmppi_core::{DT, Human, Vec2};

/// Settings of the analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnatomyParams {
    /// Collision radius, metres (0.5).
    pub radius_m: f32,
    /// Instants after a planning step over which a plan must stay clear (10 = 1 s).
    pub clear_window: usize,
    /// Reaching distance above which an episode counts as short, metres (0.5).
    pub short_reach_m: f64,
    /// A human this near the goal in the last second blocks it, metres (1.0).
    pub block_radius_m: f32,
    /// Instants at the end over which "stuck" and "blocked" are judged (20 = 2 s for stuck;
    /// blocking uses the last 10).
    pub tail_steps: usize,
    /// Less than this path over the last `tail_steps` instants is stuck, metres (0.5).
    pub stuck_m: f64,
    /// Ending this much farther than the closest approach to the goal is turning away, metres (0.5).
    pub turned_away_m: f64,
}

impl Default for AnatomyParams {
    fn default() -> Self {
        Self {
            radius_m: 0.5,
            clear_window: 10,
            short_reach_m: 0.5,
            block_radius_m: 1.0,
            tail_steps: 20,
            stuck_m: 0.5,
            turned_away_m: 0.5,
        }
    }
}

/// Who closed the gap at the first collision.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mover {
    /// The robot's speed towards the human was more than twice the human's towards the robot.
    Robot,
    /// The human's speed towards the robot was more than twice the robot's.
    Human,
    /// Both moved in.
    Both,
}

impl Mover {
    /// A short label.
    pub const fn name(self) -> &'static str {
        match self {
            Mover::Robot => "robot",
            Mover::Human => "human",
            Mover::Both => "both",
        }
    }
}

/// Why the planner did not avoid the collision, judged at the planning step just before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CollisionCause {
    /// The chosen plan was clear of the constant-velocity prediction (the planner thought it
    /// safe), or the prediction made every truly clear candidate look unsafe.
    Prediction,
    /// The chosen plan entered the radius under the planner's own prediction although some
    /// candidate stayed clear of it: the selection or refinement picked the wrong one.
    Selection,
    /// No candidate stayed clear, under the prediction or the truth: the sampler offered
    /// nothing safe (or nothing safe was left).
    Sampler,
    /// The chosen plan entered the radius under the prediction, and the planner shows no
    /// candidates to judge (plain MPPI).
    Optimizer,
    /// The human was not among the humans at the planning step (a replayed agent that
    /// entered the scene, or a track that resumed), so no planner could have seen it coming.
    /// With a plan at every step, as in `eval`, this means the human appeared (or its track
    /// jumped by more than 0.5 m) already inside the collision radius
    /// ([`CollisionFacts::tracked_steps`] = 0): its first instant there is a contact.
    Unseen,
}

impl CollisionCause {
    /// A short label.
    pub const fn name(self) -> &'static str {
        match self {
            CollisionCause::Prediction => "prediction",
            CollisionCause::Selection => "selection",
            CollisionCause::Sampler => "sampler",
            CollisionCause::Optimizer => "optimizer",
            CollisionCause::Unseen => "unseen",
        }
    }

    /// Every cause, in table order.
    pub const ALL: [CollisionCause; 5] = [
        CollisionCause::Unseen,
        CollisionCause::Prediction,
        CollisionCause::Selection,
        CollisionCause::Sampler,
        CollisionCause::Optimizer,
    ];
}

/// The plans of one planning step before a collision.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lookback {
    /// The planning step `j` (planned from the state at `j·dt`).
    pub step: usize,
    /// Candidates the planner showed.
    pub candidates: usize,
    /// Candidates that stay clear of the true humans over the window.
    pub clear_of_truth: usize,
    /// Candidates that stay clear of the constant-velocity prediction from what was observed at `j`.
    pub clear_of_prediction: usize,
    /// The chosen plan stays clear of the truth.
    pub chosen_clear_of_truth: bool,
    /// The chosen plan stays clear of the prediction.
    pub chosen_clear_of_prediction: bool,
}

/// The facts of an episode's first collision.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionFacts {
    /// The first instant `k` with a robot–human distance under the radius.
    pub step: usize,
    /// That distance, metres.
    pub dist_m: f32,
    /// The robot's speed towards that human over the step into `k`, m/s (negative: away).
    pub robot_toward_mps: f32,
    /// The human's speed towards the robot at `k`, m/s (negative: away).
    pub human_toward_mps: f32,
    /// Who closed the gap.
    pub mover: Mover,
    /// The robot's speed at `k`, m/s.
    pub robot_speed_mps: f32,
    /// Error of the constant-velocity prediction of that human's position at `k` from what
    /// was observed one step before, metres (NaN when the human was not observed then).
    pub cv_error_1_m: f32,
    /// The same from the observation 10 steps (1 s) before (NaN when there is none).
    pub cv_error_10_m: f32,
    /// For how many instants before `k` that human's track can be followed back (at most
    /// the deepest look-back); 0: it was not there one step before.
    pub tracked_steps: usize,
    /// The plans at the steps the analysis looked back to, latest first.
    pub lookbacks: Vec<Lookback>,
    /// The verdict at the latest look-back step.
    pub cause: CollisionCause,
}

/// Why an episode ended far from its goal, tested in this order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShortCause {
    /// A human stood within the block radius of the goal in the last second.
    Blocked,
    /// The robot had been nearer the goal and ended farther away.
    TurnedAway,
    /// The robot barely moved over the last two seconds.
    Stuck,
    /// The robot kept moving but its way was too long for the episode.
    Detour,
}

impl ShortCause {
    /// A short label.
    pub const fn name(self) -> &'static str {
        match self {
            ShortCause::Blocked => "blocked",
            ShortCause::TurnedAway => "turned-away",
            ShortCause::Stuck => "stuck",
            ShortCause::Detour => "detour",
        }
    }

    /// Every cause, in table order.
    pub const ALL: [ShortCause; 4] =
        [ShortCause::Blocked, ShortCause::TurnedAway, ShortCause::Stuck, ShortCause::Detour];
}

/// The facts of an episode that ended far from its goal.
#[derive(Debug, Clone, PartialEq)]
pub struct ShortFacts {
    /// `‖x_T − g‖`, metres.
    pub reach_m: f64,
    /// Start-to-goal distance, metres.
    pub straight_m: f64,
    /// Path length, metres.
    pub path_len_m: f64,
    /// Closest approach to the goal over the episode, metres.
    pub closest_m: f64,
    /// Path length over the last `tail_steps` instants, metres.
    pub tail_path_m: f64,
    /// Nearest human to the goal over the last 10 instants, metres (inf without humans).
    pub human_at_goal_m: f32,
    /// The verdict.
    pub cause: ShortCause,
}

/// Distance from `p` to the human of `humans` nearest to it (inf without humans).
fn nearest(p: Vec2, humans: &[Human]) -> f32 {
    humans.iter().map(|h| (h.pos - p).norm()).filter(|d| d.is_finite()).fold(f32::INFINITY, f32::min)
}

/// Whether `path` (robot centre at instants `j, j+1, …`) stays at least `r` from every human
/// of `humans_at(j + t)` for `t = 1..=window` (as far as both go).
fn clear_of(path: &[Vec2], j: usize, window: usize, r: f32, humans_at: &dyn Fn(usize) -> Option<Vec<Vec2>>) -> bool {
    for (t, p) in path.iter().enumerate().skip(1).take(window) {
        let Some(hs) = humans_at(j + t) else { break };
        if hs.iter().any(|q| (q - p).norm() < r) {
            return false;
        }
    }
    true
}

/// The plans at step `snap.step`, judged against the truth and the prediction.
pub fn lookback(traj: &Trajectory, snap: &PlanSnapshot, p: &AnatomyParams) -> Lookback {
    let j = snap.step;
    let truth = |k: usize| traj.humans.get(k).map(|hs| hs.iter().map(|h| h.pos).collect());
    let observed = traj.observed.get(j).cloned().unwrap_or_default();
    let predicted = |k: usize| Some(observed.iter().map(|h| h.predict(k - j)).collect());
    let w = p.clear_window;
    let clear_t = |path: &[Vec2]| clear_of(path, j, w, p.radius_m, &truth);
    let clear_p = |path: &[Vec2]| clear_of(path, j, w, p.radius_m, &predicted);
    Lookback {
        step: j,
        candidates: snap.candidates.len(),
        clear_of_truth: snap.candidates.iter().filter(|c| clear_t(&c.path)).count(),
        clear_of_prediction: snap.candidates.iter().filter(|c| clear_p(&c.path)).count(),
        chosen_clear_of_truth: clear_t(&snap.path),
        chosen_clear_of_prediction: clear_p(&snap.path),
    }
}

/// The verdict of a look-back (see [`CollisionCause`]).
pub fn verdict(l: &Lookback) -> CollisionCause {
    if l.chosen_clear_of_prediction {
        CollisionCause::Prediction
    } else if l.candidates == 0 {
        CollisionCause::Optimizer
    } else if l.clear_of_prediction > 0 {
        CollisionCause::Selection
    } else if l.clear_of_truth > 0 {
        CollisionCause::Prediction
    } else {
        CollisionCause::Sampler
    }
}

/// The human of `humans` (one step earlier) that `h` came from: both the crowd and the
/// replays move a human by `pos += vel·dt` with the new velocity, so it stood at
/// `h.pos − h.vel·dt`; `None` when nobody is within 0.5 m of that.
fn came_from(h: &Human, humans: &[Human]) -> Option<Human> {
    let p = h.pos - h.vel * DT;
    humans
        .iter()
        .copied()
        .map(|q| (q, (q.pos - p).norm()))
        .filter(|(_, d)| *d < 0.5)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(q, _)| q)
}

/// The facts of the first collision at instant `k` of `traj`, with the snapshots of the steps
/// before it (any order); `None` when nobody is within the radius at `k`.
pub fn collision_facts(
    traj: &Trajectory,
    k: usize,
    snaps: &[PlanSnapshot],
    p: &AnatomyParams,
) -> Option<CollisionFacts> {
    let robot = traj.robot.get(k)?.pos;
    let humans = traj.humans.get(k)?;
    let (hi, dist) = humans
        .iter()
        .enumerate()
        .map(|(i, h)| (i, (h.pos - robot).norm()))
        .filter(|(_, d)| d.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    if dist >= p.radius_m {
        return None;
    }
    let h = humans[hi];
    let prev = traj.robot.get(k.wrapping_sub(1)).map_or(robot, |s| s.pos);
    let v_robot = (robot - prev) / DT;
    let n = if dist > 1e-6 { (h.pos - robot) / dist } else { Vec2::zeros() };
    let robot_toward = v_robot.dot(&n);
    let human_toward = -h.vel.dot(&n);
    let mover = if robot_toward > 2.0 * human_toward.max(0.0) {
        Mover::Robot
    } else if human_toward > 2.0 * robot_toward.max(0.0) {
        Mover::Human
    } else {
        Mover::Both
    };
    // Constant-velocity error from the observation `back` steps before: follow the true
    // track back to then, take what was observed nearest to it, predict forward.
    let cv_error = |back: usize| -> f32 {
        let Some(j) = k.checked_sub(back) else { return f32::NAN };
        let mut cur = h;
        for t in (j..k).rev() {
            match traj.humans.get(t).and_then(|hs| came_from(&cur, hs)) {
                Some(q) => cur = q,
                None => return f32::NAN,
            }
        }
        let obs = traj.observed.get(j).map(Vec::as_slice).unwrap_or_default();
        obs.iter()
            .min_by(|a, b| (a.pos - cur.pos).norm().total_cmp(&(b.pos - cur.pos).norm()))
            .map_or(f32::NAN, |o| (o.predict(back) - h.pos).norm())
    };
    let mut snaps: Vec<&PlanSnapshot> = snaps.iter().filter(|s| s.step < k).collect();
    snaps.sort_by_key(|s| std::cmp::Reverse(s.step));
    let lookbacks: Vec<Lookback> = snaps.iter().map(|s| lookback(traj, s, p)).collect();
    // How far back the colliding human's track goes (as far as the deepest look-back).
    let deepest = snaps.iter().map(|s| k - s.step).max().unwrap_or(1).max(10);
    let mut tracked_steps = 0;
    let mut cur = h;
    for t in (k.saturating_sub(deepest)..k).rev() {
        match traj.humans.get(t).and_then(|hs| came_from(&cur, hs)) {
            Some(q) => {
                cur = q;
                tracked_steps += 1;
            }
            None => break,
        }
    }
    let cause = match lookbacks.first() {
        Some(l) if k - l.step > tracked_steps => CollisionCause::Unseen,
        Some(l) => verdict(l),
        None if tracked_steps == 0 => CollisionCause::Unseen,
        None => CollisionCause::Optimizer,
    };
    Some(CollisionFacts {
        step: k,
        dist_m: dist,
        robot_toward_mps: robot_toward,
        human_toward_mps: human_toward,
        mover,
        robot_speed_mps: v_robot.norm(),
        cv_error_1_m: cv_error(1),
        cv_error_10_m: cv_error(10),
        tracked_steps,
        lookbacks,
        cause,
    })
}

/// Why `traj` ended `reach_m` from its goal; `None` when that is within the short threshold.
pub fn short_facts(traj: &Trajectory, p: &AnatomyParams) -> Option<ShortFacts> {
    let last = traj.robot.last()?.pos;
    let reach = f64::from((last - traj.goal).norm());
    if reach <= p.short_reach_m {
        return None;
    }
    let pos: Vec<Vec2> = traj.robot.iter().map(|s| s.pos).collect();
    let seg = |a: &[Vec2]| a.windows(2).map(|w| f64::from((w[1] - w[0]).norm())).sum::<f64>();
    let closest = pos.iter().map(|q| f64::from((q - traj.goal).norm())).fold(f64::INFINITY, f64::min);
    let tail = &pos[pos.len().saturating_sub(p.tail_steps + 1)..];
    let tail_path = seg(tail);
    let human_at_goal =
        traj.humans.iter().rev().take(10).map(|hs| nearest(traj.goal, hs)).fold(f32::INFINITY, f32::min);
    let cause = if human_at_goal < p.block_radius_m {
        ShortCause::Blocked
    } else if reach > closest + p.turned_away_m {
        ShortCause::TurnedAway
    } else if tail_path < p.stuck_m {
        ShortCause::Stuck
    } else {
        ShortCause::Detour
    };
    Some(ShortFacts {
        reach_m: reach,
        straight_m: f64::from((pos[0] - traj.goal).norm()),
        path_len_m: seg(&pos),
        closest_m: closest,
        tail_path_m: tail_path,
        human_at_goal_m: human_at_goal,
        cause,
    })
}
