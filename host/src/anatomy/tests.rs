use super::classify::*;
use super::*;
use crate::eval::runner::{Candidate, PlanSnapshot, Trajectory};
use flowmppi_core::{Human, RobotState, Vec2};

fn at(x: f32, y: f32) -> RobotState {
    RobotState::at_rest(Vec2::new(x, y), 0.0)
}

/// A robot along `robot(k)` and humans `humans(k)` (observed exactly) for `t + 1` instants.
fn traj(t: usize, robot: impl Fn(usize) -> Vec2, humans: impl Fn(usize) -> Vec<Human>, goal: Vec2) -> Trajectory {
    Trajectory {
        goal,
        robot: (0..=t).map(|k| at(robot(k).x, robot(k).y)).collect(),
        humans: (0..=t).map(&humans).collect(),
        observed: (0..t).map(&humans).collect(),
        controls: vec![Vec2::zeros(); t],
        snapshots: Vec::new(),
    }
}

fn path(from: Vec2, step: Vec2, n: usize) -> Vec<Vec2> {
    (0..=n).map(|i| from + step * i as f32).collect()
}

#[test]
fn robot_driving_into_a_standing_human() {
    // Robot at 1 m/s along +x from (0, 0); a human stands at (2, 0): first under 0.5 m at k = 16.
    let tr = traj(
        20,
        |k| Vec2::new(0.1 * k as f32, 0.0),
        |_| vec![Human::new(Vec2::new(2.0, 0.0), Vec2::zeros())],
        Vec2::new(5.0, 0.0),
    );
    let c = collision_facts(&tr, 16, &[], &AnatomyParams::default()).unwrap();
    assert_eq!(c.mover, Mover::Robot);
    assert!((c.robot_toward_mps - 1.0).abs() < 1e-4 && c.human_toward_mps.abs() < 1e-6);
    assert!(c.cv_error_1_m < 1e-6 && c.cv_error_10_m < 1e-6, "a standing human is predicted exactly");
    assert_eq!(c.cause, CollisionCause::Optimizer, "no snapshots: nothing to judge");
    assert_eq!(c.tracked_steps, 10);
    assert!(collision_facts(&tr, 10, &[], &AnatomyParams::default()).is_none(), "1 m away at k = 10");
}

#[test]
fn human_walking_into_a_standing_robot_and_a_turning_human() {
    // The human walks at 1 m/s along −x towards a robot at rest at the origin.
    let walker = |k: usize| vec![Human::new(Vec2::new(2.0 - 0.1 * k as f32, 0.0), Vec2::new(-1.0, 0.0))];
    let tr = traj(20, |_| Vec2::zeros(), walker, Vec2::new(5.0, 0.0));
    let c = collision_facts(&tr, 16, &[], &AnatomyParams::default()).unwrap();
    assert_eq!(c.mover, Mover::Human);
    assert!((c.human_toward_mps - 1.0).abs() < 1e-4);
    assert!(c.cv_error_10_m < 1e-5);
    // A human who walked +y until k = 10, then turned to −x: the 1 s prediction is off by √2 m.
    let turner = |k: usize| {
        let (pos, vel) = if k <= 10 {
            (Vec2::new(1.0, -1.0 + 0.1 * k as f32), Vec2::new(0.0, 1.0))
        } else {
            (Vec2::new(1.0 - 0.1 * (k - 10) as f32, 0.0), Vec2::new(-1.0, 0.0))
        };
        vec![Human::new(pos, vel)]
    };
    let tr = traj(20, |_| Vec2::zeros(), turner, Vec2::new(5.0, 0.0));
    let c = collision_facts(&tr, 16, &[], &AnatomyParams::default()).unwrap();
    // Observed at k = 6 at (1, −0.4) moving +y: predicted (1, 0.6) at k = 16, truth (0.4, 0).
    assert!((c.cv_error_10_m - (0.6f32 * 0.6 + 0.6 * 0.6).sqrt()).abs() < 1e-4, "{}", c.cv_error_10_m);
}

fn snapshot(step: usize, chosen: Vec<Vec2>, cands: Vec<Vec<Vec2>>) -> PlanSnapshot {
    PlanSnapshot {
        step,
        state: at(chosen[0].x, chosen[0].y),
        controls: vec![],
        path: chosen,
        candidates: cands.into_iter().map(|p| Candidate { group: 0, path: p }).collect(),
    }
}

#[test]
fn verdicts_tell_prediction_selection_and_sampler_apart() {
    // A human at (1.2, 0) that the planner observes standing but that truly walks −x at 1 m/s.
    let truth = |k: usize| vec![Human::new(Vec2::new(1.2 - 0.1 * k as f32, 0.0), Vec2::new(-1.0, 0.0))];
    let mut tr = traj(12, |_| Vec2::zeros(), truth, Vec2::new(5.0, 0.0));
    tr.observed = (0..12).map(|_| vec![Human::new(Vec2::new(1.2, 0.0), Vec2::zeros())]).collect();
    let p = AnatomyParams::default();
    let stay = path(Vec2::zeros(), Vec2::zeros(), 10);
    let dodge = path(Vec2::zeros(), Vec2::new(0.0, 0.2), 10);
    let ahead = path(Vec2::zeros(), Vec2::new(0.1, 0.0), 10);
    // Staying looks clear of the standing prediction (1.2 m) but the true walker arrives.
    let l = lookback(&tr, &snapshot(0, stay.clone(), vec![dodge.clone()]), &p);
    assert!(l.chosen_clear_of_prediction && !l.chosen_clear_of_truth);
    assert_eq!((l.candidates, l.clear_of_truth, l.clear_of_prediction), (1, 1, 1));
    assert_eq!(verdict(&l), CollisionCause::Prediction);
    // Driving ahead enters the radius even under the prediction, while dodging was clear.
    let l = lookback(&tr, &snapshot(0, ahead.clone(), vec![ahead.clone(), dodge]), &p);
    assert_eq!(verdict(&l), CollisionCause::Selection);
    // Only bad candidates.
    let l = lookback(&tr, &snapshot(0, ahead.clone(), vec![ahead.clone()]), &p);
    assert_eq!(verdict(&l), CollisionCause::Sampler);
    // No candidates at all.
    let l = lookback(&tr, &snapshot(0, ahead, vec![]), &p);
    assert_eq!(verdict(&l), CollisionCause::Optimizer);
}

#[test]
fn short_episodes_by_cause() {
    let p = AnatomyParams::default();
    let goal = Vec2::new(6.0, 0.0);
    let none = |_| Vec::new();
    // Reached: not short.
    assert!(short_facts(&traj(80, |k| Vec2::new(0.075 * k as f32, 0.0), none, goal), &p).is_none());
    // Blocked: a human stands 0.5 m from the goal.
    let guard = |_| vec![Human::new(Vec2::new(6.0, 0.5), Vec2::zeros())];
    let f = short_facts(&traj(80, |k| Vec2::new(0.05 * k as f32, 0.0), guard, goal), &p).unwrap();
    assert_eq!(f.cause, ShortCause::Blocked);
    assert!((f.reach_m - 2.0).abs() < 1e-5);
    // Turned away: at the goal at k = 60, then back 1 m.
    let back = |k: usize| Vec2::new(if k <= 60 { 0.1 * k as f32 } else { 6.0 - 0.05 * (k - 60) as f32 }, 0.0);
    assert_eq!(short_facts(&traj(80, back, none, goal), &p).unwrap().cause, ShortCause::TurnedAway);
    // Stuck: stopped at x = 3 from k = 30.
    let stop = |k: usize| Vec2::new(0.1 * k.min(30) as f32, 0.0);
    assert_eq!(short_facts(&traj(80, stop, none, goal), &p).unwrap().cause, ShortCause::Stuck);
    // Detour: a wide arc that is still moving at the end.
    let arc = |k: usize| {
        let a = std::f32::consts::PI * k as f32 / 100.0;
        Vec2::new(3.0 - 3.0 * a.cos(), 3.0 * a.sin())
    };
    let f = short_facts(&traj(80, arc, none, goal), &p).unwrap();
    assert_eq!(f.cause, ShortCause::Detour);
    assert!(f.path_len_m > f.straight_m);
}

#[test]
fn analyse_agrees_with_the_eval_summary_and_writes_its_tables() {
    let env = EnvSource::Sfm { name: "sfm", params: crate::env::SfmParams::default() };
    let config = crate::planner_config::PlannerConfig::reference().with_set("mppi.samples=64").unwrap();
    let p = AnatomyParams::default();
    let a = analyse(&env, Dynamics::DoubleIntegrator, "mppi", 0, 6, 2, None, &config, &[1, 5], &p).unwrap();
    let collided = (a.summary.collision_pct / 100.0 * a.episodes as f64).round() as usize;
    assert_eq!(a.collisions.len(), collided, "every collision is analysed");
    for r in &a.collisions {
        assert!(r.facts.dist_m < 0.5);
        assert!(
            matches!(r.facts.cause, CollisionCause::Optimizer | CollisionCause::Prediction),
            "MPPI shows no candidates: {:?}",
            r.facts.cause
        );
    }
    let md = tables("sfm", std::slice::from_ref(&a));
    assert!(md.contains("| mppi | double-integrator | 6 |"), "{md}");
    let csv = short_csv("sfm", &a.short);
    assert_eq!(csv.lines().count(), 1 + a.short.len());
}

#[test]
fn a_human_who_appears_next_to_the_robot_is_unseen() {
    // Nobody until k = 8, then a human 0.3 m from the standing robot.
    let pop = |k: usize| if k < 8 { vec![] } else { vec![Human::new(Vec2::new(0.3, 0.0), Vec2::zeros())] };
    let tr = traj(12, |_| Vec2::zeros(), pop, Vec2::new(5.0, 0.0));
    let snap = snapshot(7, path(Vec2::zeros(), Vec2::zeros(), 10), vec![path(Vec2::zeros(), Vec2::zeros(), 10)]);
    let c = collision_facts(&tr, 8, &[snap], &AnatomyParams::default()).unwrap();
    assert_eq!((c.tracked_steps, c.cause), (0, CollisionCause::Unseen));
    assert!(c.cv_error_1_m.is_nan());
}
