//! The social-force crowd on its own (no robot): humans repel each other and reach their
//! goals.
//!
//! Why the bounds are what they are: the reference model is weak at close range. With
//! A = 2.1 m²/s², B = 0.5 m and a barrier look-back of one 0.1 s step, the repulsion of a
//! still neighbour is 4.2·e^(−d/0.5) m/s² — 1.5 m/s² at 0.5 m — while the goal force can reach
//! (1.3 + 1.69)/0.5 ≈ 6 m/s², and two humans closing head-on at 2.6 m/s move 0.26 m towards
//! each other per step, so they can even step past each other. No 0.5 m personal space is
//! promised; what the model does promise, and what is tested, is
//! - far fewer close encounters than the same crowd without repulsion (A = 0), and a typical
//!   scenario's closest pair stays well clear of overlapping;
//! - a walker aimed through a standing human is deflected from its straight line;
//! - nearly everybody reaches its goal in 60 s, over three times the longest straight walk
//!   (√200 m ≈ 14.1 m at 0.8 m/s ≈ 17.7 s).

use flowmppi_core::{RobotState, Vec2};
use flowmppi_host::env::{Environment, SfmParams, SocialForceEnv};

const SEEDS: u64 = 40;

fn no_robot() -> SfmParams {
    SfmParams { react_to_robot: false, ..SfmParams::default() }
}

/// The robot far away as well, so that even a reactive crowd could not feel it.
fn far_robot() -> RobotState {
    RobotState::at_rest(Vec2::new(1.0e4, 1.0e4), 0.0)
}

/// Over `SEEDS` scenarios × `steps`: (pair-instants closer than 0.2 m, pair-instants in all,
/// each scenario's minimum pairwise distance over t ≥ dt, fraction of humans stopped at goal).
fn crowd_stats(p: SfmParams, steps: usize) -> (usize, usize, Vec<f32>, f64) {
    let (mut close, mut all, mut mins) = (0usize, 0usize, Vec::new());
    let (mut reached, mut humans) = (0usize, 0usize);
    for seed in 0..SEEDS {
        let mut e = SocialForceEnv::new(p, seed).unwrap();
        let mut m = f32::INFINITY;
        for _ in 0..steps {
            e.step(&far_robot());
            let h = e.humans();
            for i in 0..h.len() {
                for j in i + 1..h.len() {
                    let d = (h[i].pos - h[j].pos).norm();
                    close += usize::from(d < 0.2);
                    all += 1;
                    m = m.min(d);
                }
            }
        }
        mins.push(m);
        reached += e.stopped().iter().filter(|s| **s).count();
        humans += e.humans().len();
    }
    mins.sort_by(f32::total_cmp);
    (close, all, mins, reached as f64 / humans as f64)
}

#[test]
fn crowd_keeps_apart_and_reaches_goals() {
    let (close, all, mins, reached) = crowd_stats(no_robot(), 600);
    let (close0, all0, mins0, _) = crowd_stats(SfmParams { repulsion_a: 0.0, ..no_robot() }, 600);
    assert_eq!(all, all0);
    // Measured (40 seeds, 60 s): about 20× fewer pair-instants under 0.2 m with repulsion.
    assert!(close * 5 < close0, "repulsion should cut close encounters: {close} vs {close0} without");
    // Median closest pair per scenario: ≈ 0.17 m with repulsion, ≈ 0.04 m without.
    let median = mins[mins.len() / 2];
    assert!(median > 0.1, "median closest pair {median} m");
    assert!(median > 2.0 * mins0[mins0.len() / 2]);
    // About 97 % stop at their goal; the rest are pinned by neighbours standing at nearby goals.
    assert!(reached > 0.93, "only {:.1} % reached their goals in 60 s", 100.0 * reached);
}

#[test]
fn walker_is_deflected_by_a_standing_human() {
    // Straight line (0, 0) → (8, 0.1) passes 0.05 m from a human standing at (4, 0).
    let hs = [(Vec2::new(0.0, 0.0), Vec2::new(8.0, 0.1), 1.3), (Vec2::new(4.0, 0.0), Vec2::new(4.0, 0.0), 1.0)];
    let closest = |p: SfmParams| {
        let mut e = SocialForceEnv::from_agents(p, &hs, 0).unwrap();
        let mut m = f32::INFINITY;
        for _ in 0..150 {
            e.step(&far_robot());
            m = m.min((e.humans()[0].pos - e.humans()[1].pos).norm());
        }
        (m, e.stopped())
    };
    let (with, stopped) = closest(no_robot());
    let (without, _) = closest(SfmParams { repulsion_a: 0.0, ..no_robot() });
    assert!(without < 0.07, "without repulsion it walks straight: {without}");
    assert!(with > 0.12, "with repulsion it steps aside: {with}");
    assert_eq!(stopped, vec![true, true], "the walker still reaches its goal");
}

#[test]
fn crowd_ignores_a_far_robot_and_feels_a_near_one() {
    // A reactive crowd with the robot 10 km away evolves exactly like a robot-blind one.
    let mut a = SocialForceEnv::new(SfmParams::default(), 5).unwrap();
    let mut b = SocialForceEnv::new(no_robot(), 5).unwrap();
    for _ in 0..80 {
        a.step(&far_robot());
        b.step(&far_robot());
    }
    assert_eq!(a.humans(), b.humans());
    // A robot standing in the middle of the area changes the crowd.
    let mut c = SocialForceEnv::new(SfmParams::default(), 5).unwrap();
    let mid = RobotState::at_rest(Vec2::new(3.0, 3.0), 0.0);
    for _ in 0..80 {
        c.step(&mid);
    }
    assert_ne!(a.humans(), c.humans());
}
