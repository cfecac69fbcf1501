//! Replay environment: humans at the same instant as the robot, presence by validity, and a
//! synthetic suite built from a Social-GAN file.

use flowmppi_host::data::AgentLabel;
use flowmppi_host::data::suite::{self, ReplayAgent, STEPS, Scenario, Suite};
use flowmppi_host::env::Environment;
use flowmppi_host::scratch::ScratchDir;

/// A robot standing at the origin; agent 1 walks along y = 0.2 from x = −4 to x = 4 at 1 m/s;
/// agent 2 passes 1 m away; agent 3 stands 0.3 m from the robot but is tracked only at steps
/// 50..=60.
fn synthetic_suite() -> Suite {
    let walk = (0..=STEPS).map(|t| Some([-4.0 + 0.1 * t as f64, 0.2])).collect();
    let far = (0..=STEPS).map(|t| Some([-4.0 + 0.1 * t as f64, -1.0])).collect();
    let blink = (0..=STEPS).map(|t| (50..=60).contains(&t).then_some([0.3, 0.0])).collect();
    let sc = Scenario {
        source: "synthetic".into(),
        robot_id: 0,
        k0: 0,
        start: [0.0, 0.0],
        heading: 0.0,
        goal: [5.0, 0.0],
        robot_path: (0..=STEPS).map(|t| [t as f64 / 16.0, 0.0]).collect(),
        agents: vec![
            ReplayAgent { id: 1, label: AgentLabel::Pedestrian, pos: walk },
            ReplayAgent { id: 2, label: AgentLabel::Biker, pos: far },
            ReplayAgent { id: 3, label: AgentLabel::Pedestrian, pos: blink },
        ],
    };
    Suite {
        name: "synthetic".into(),
        rule: "hand-made".into(),
        selection: "one scenario".into(),
        candidates: 1,
        scenarios: vec![sc],
    }
}

#[test]
fn collision_exactly_when_an_agent_walks_through_the_robot() {
    let dir = ScratchDir::new("data-replay").unwrap();
    let p = dir.join("synthetic.suite");
    synthetic_suite().write(&p).unwrap();
    let s = suite::read_suite(&p).unwrap();
    assert_eq!(s.to_text(), synthetic_suite().to_text(), "read back = written (to 0.1 mm)");
    assert_eq!((s.len(), s.counts().agents, s.counts().bicyclists), (1, 3, 1));
    let mut env = flowmppi_host::env::replay::ReplayEnv::of_suite(&s, 0).unwrap();
    let robot = env.robot_start();
    assert_eq!((robot.pos.x, robot.pos.y, robot.heading), (0.0, 0.0, 0.0));
    assert_eq!(robot.vel.norm(), 0.0);
    assert_eq!(env.steps(), 80);
    assert_eq!((env.goal().x, env.goal().y), (5.0, 0.0));
    let mut colliding = Vec::new();
    for t in 0..=env.steps() {
        assert_eq!(env.step_index(), t);
        let hs = env.humans();
        let expect_present = if (50..=60).contains(&t) { 3 } else { 2 };
        assert_eq!(hs.len(), expect_present, "step {t}");
        // Agent 1: position at this very instant, velocity (1, 0) m/s.
        assert!((hs[0].pos.x - (-4.0 + 0.1 * t as f32)).abs() < 1e-5 && (hs[0].pos.y - 0.2).abs() < 1e-6);
        assert!((hs[0].vel.x - 1.0).abs() < 1e-3 && hs[0].vel.y.abs() < 1e-3, "step {t}: {:?}", hs[0].vel);
        if hs.iter().any(|h| (h.pos - robot.pos).norm() < 0.5) {
            colliding.push(t);
        }
        if t < env.steps() {
            env.step(&robot);
        }
    }
    // |x| < √(0.5² − 0.2²) = 0.458 m ⇔ t ∈ (35.4, 44.6); agent 3 adds 50..=60.
    let want: Vec<usize> = (36..=44).chain(50..=60).collect();
    assert_eq!(colliding, want);
    // Stepping past the end keeps the last instant.
    env.step(&robot);
    assert_eq!(env.step_index(), 80);
}

#[test]
fn suite_from_a_social_gan_file_is_deterministic() {
    // Robot candidate 1 walks along +x for 12 s; 2, 3, 4 cross its path; 5 is far away.
    let mut rows = Vec::new();
    for f in (0..=300).step_by(10) {
        let t = f as f64 * 0.04;
        rows.push((f, 1, t * 1.0, 0.0));
        rows.push((f, 2, 4.0, -5.0 + t));
        rows.push((f, 3, 6.0, 5.0 - t));
        rows.push((f, 4, 2.0 + 0.1 * t, 3.0 - 0.5 * t));
        rows.push((f, 5, 50.0, 50.0 + t));
    }
    let body: String = rows.iter().map(|(f, id, x, y)| format!("{f}.0\t{id}.0\t{x}\t{y}\r\n")).collect();
    let dir = ScratchDir::new("data-replay-sgan").unwrap();
    let p = dir.join("crowds_synthetic.txt");
    std::fs::write(&p, body.trim_end()).unwrap();
    let a = suite::build_suite_from_sgan_file(&p, 300, &suite::SuiteRule::default()).unwrap();
    let b = suite::build_suite_from_sgan_file(&p, 300, &suite::SuiteRule::default()).unwrap();
    assert_eq!(a.to_text().as_bytes(), b.to_text().as_bytes());
    assert!(!a.is_empty());
    let sc = a.scenarios.iter().find(|s| s.robot_id == 1).expect("agent 1 becomes a robot");
    assert_eq!((sc.start, sc.goal), ([0.0, 0.0], [8.0, 0.0]));
    let env = flowmppi_host::env::replay::ReplayEnv::of_suite(&a, 0).unwrap();
    assert_eq!(env.humans().len(), a.scenarios[0].agents.iter().filter(|ag| ag.pos[0].is_some()).count());
    // A file in which nobody interacts has no scenario: an error, not an empty suite.
    let q = dir.join("lonely.txt");
    std::fs::write(&q, "0\t1\t0\t0\n10\t1\t1\t0\n").unwrap();
    assert!(suite::build_suite_from_sgan_file(&q, 300, &suite::SuiteRule::default()).is_err());
}

/// The velocity window: an agent that zig-zags ±5 cm across its line of walk every step is seen
/// moving across at 1 m/s by the one-step difference and at ≤ 1/3 m/s by a 3-step window; the
/// window never reaches across a gap in the track, falls back to the forward difference at an
/// entry, and a window of 1 is the reported protocol bit for bit.
#[test]
fn a_velocity_window_smooths_over_the_unbroken_track_only() {
    let zig = |t: usize| if t.is_multiple_of(2) { 0.05 } else { -0.05 };
    // Tracked at 0..=30 and 40..=80 (a gap at 31..=39).
    let pos = (0..=STEPS).map(|t| (!(31..=39).contains(&t)).then(|| [0.1 * t as f64, zig(t)])).collect();
    let mut s = synthetic_suite();
    s.scenarios[0].agents = vec![ReplayAgent { id: 7, label: AgentLabel::Pedestrian, pos }];
    let sc = s.scenarios[0].clone();
    let mut one = flowmppi_host::env::replay::ReplayEnv::new(sc.clone());
    let mut win = flowmppi_host::env::replay::ReplayEnv::with_velocity_window(sc.clone(), 3);
    let mut same = flowmppi_host::env::replay::ReplayEnv::with_velocity_window(sc, 1);
    let robot = one.robot_start();
    for t in 0..=STEPS {
        let (a, b, c) = (one.humans().to_vec(), win.humans().to_vec(), same.humans().to_vec());
        assert_eq!(a, c, "window 1 = the default, step {t}");
        assert_eq!(a.len(), b.len());
        if let (Some(a), Some(b)) = (a.first(), b.first()) {
            assert_eq!(a.pos, b.pos, "positions are never smoothed");
            // Steps since the track (re)started: 0 at an entry (forward difference).
            let since = if t >= 40 { t - 40 } else { t };
            let j = since.min(3);
            if j == 0 {
                assert_eq!(a.vel, b.vel, "step {t}: an entry has no history to smooth over");
            } else {
                let want_y = (zig(t) - zig(t - j)) / (j as f64 * 0.1);
                assert!((b.vel.x - 1.0).abs() < 1e-3, "step {t}: {:?}", b.vel);
                assert!((f64::from(b.vel.y) - want_y).abs() < 1e-3, "step {t}: {:?} want {want_y}", b.vel);
                assert!((a.vel.y.abs() - 1.0).abs() < 1e-3, "step {t}: one step sees ±1 m/s across");
                if j == 3 {
                    assert!(b.vel.y.abs() < 0.34, "step {t}: {:?}", b.vel);
                }
            }
        }
        one.step(&robot);
        win.step(&robot);
        same.step(&robot);
    }
}
