//! The goal hold: a robot that has arrived stands still instead of dithering, gives way to
//! people who come at it, changes nothing while it is off or not arrived, and answers bad
//! input as the planner inside does.

use flowmppi_core::goal_hold::{GoalHold, GoalHoldConfig};
use flowmppi_core::planner::{MppiPlanner, MppiPlannerConfig, Plan};
use flowmppi_core::refine::mppi::HorizonMode;
use flowmppi_core::{ConfigError, Error, Human, Observation, Planner, Robot, RobotKind, RobotModel, RobotState, Vec2};

fn on(radius_m: f32) -> GoalHoldConfig {
    GoalHoldConfig { radius_m, ..GoalHoldConfig::default() }
}

/// A planner that never settles: every step a different control within the limits (a fixed
/// xorshift stream), a sequence of `len` such controls. Errors on a non-finite state or goal,
/// as every planner of the core does.
struct Dither {
    robot: Robot,
    state: u64,
    len: usize,
    seq: [Vec2; 80],
    calls: usize,
}

impl Dither {
    fn new(robot: Robot, len: usize) -> Self {
        Self { robot, state: 0x9E37_79B9_7F4A_7C15, len, seq: [Vec2::zeros(); 80], calls: 0 }
    }
    fn next(&mut self) -> f32 {
        self.state ^= self.state << 13;
        self.state ^= self.state >> 7;
        self.state ^= self.state << 17;
        (self.state >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    }
}

impl Planner for Dither {
    fn plan(&mut self, obs: &Observation<'_>) -> Result<Plan<'_>, Error> {
        if !(obs.robot.pos.iter().all(|c| c.is_finite()) && obs.robot.heading.is_finite()) {
            return Err(Error::InvalidRobotState);
        }
        if !obs.goal.iter().all(|c| c.is_finite()) {
            return Err(Error::InvalidGoal);
        }
        self.calls += 1;
        let lim = self.robot.limits();
        for t in 0..self.len {
            let (a, b) = (self.next(), self.next());
            self.seq[t] = lim.clamp(Vec2::new(a * lim.hi.x, b * lim.hi.y));
        }
        Ok(Plan { control: self.seq[0], sequence: &self.seq[..self.len], cost: 1.0 })
    }
    fn reset(&mut self, _seed: u64) {}
    fn name(&self) -> &'static str {
        "dither"
    }
}

const KINDS: [RobotKind; 3] = [RobotKind::Unicycle, RobotKind::DoubleIntegrator, RobotKind::SingleIntegrator];

/// Runs `p` for `steps` steps from `start` towards `goal` past `humans` (moving at constant
/// velocity); returns the final state, the path length and the held steps.
fn drive(
    p: &mut dyn Planner,
    robot: Robot,
    start: RobotState,
    goal: Vec2,
    humans: &[Human],
    steps: usize,
) -> (RobotState, f32, usize) {
    let (mut s, mut path, mut held) = (start, 0.0, 0);
    for k in 0..steps {
        let now: Vec<Human> = humans.iter().map(|h| Human::new(h.predict(k), h.vel)).collect();
        let plan = p.plan(&Observation { robot: s, goal, humans: &now }).unwrap();
        assert_eq!(plan.sequence[0], plan.control);
        assert!(robot.limits().contains(plan.control));
        let next = robot.step(&s, plan.control);
        path += (next.pos - s.pos).norm();
        held += usize::from(p.last_step_held_goal());
        s = next;
    }
    (s, path, held)
}

#[test]
fn an_arrived_robot_stands_instead_of_dithering() {
    let goal = Vec2::new(1.0, 2.0);
    for kind in KINDS {
        let robot = kind.model();
        let start = RobotState { pos: goal + Vec2::new(0.02, -0.01), heading: 0.3, vel: Vec2::zeros() };
        let (_, bare_path, bare_held) = drive(&mut Dither::new(robot, 80), robot, start, goal, &[], 50);
        assert!(bare_path > 1.0 && bare_held == 0, "{kind:?}: without the hold it wanders {bare_path} m");
        let mut held = GoalHold::<_, 80>::new(Dither::new(robot, 80), robot, on(0.05)).unwrap();
        let (end, path, n) = drive(&mut held, robot, start, goal, &[], 50);
        assert_eq!(n, 50, "{kind:?}: held at every step");
        assert_eq!(held.held_steps(), 50);
        assert_eq!((path, end.pos), (0.0, start.pos), "{kind:?}: it stands where it arrived");
        // The planner inside still ran at every step (its state follows the episode).
        assert_eq!(held.inner().calls, 50);
        held.reset(1);
        assert_eq!(held.held_steps(), 0, "a reset forgets the count");
    }
}

#[test]
fn the_held_plan_is_the_braking_sequence_as_long_as_the_planners() {
    let goal = Vec2::zeros();
    // A double integrator rolling at 0.3 m/s, whose braking ends within 5 cm of the goal.
    let robot = RobotKind::DoubleIntegrator.model();
    let s = RobotState { pos: Vec2::new(-0.02, 0.0), heading: 0.0, vel: Vec2::new(0.3, 0.0) };
    for len in [1, 7, 80] {
        let mut p = GoalHold::<_, 80>::new(Dither::new(robot, len), robot, on(0.05)).unwrap();
        let plan = p.plan(&Observation { robot: s, goal, humans: &[] }).unwrap();
        assert_eq!(plan.sequence.len(), len);
        let mut x = s;
        for u in plan.sequence {
            assert_eq!(*u, robot.brake(&x));
            x = robot.step(&x, *u);
        }
        assert_eq!(plan.cost, 1.0, "the planner's cost is reported");
        assert!(p.last_step_held_goal());
    }
    // Faster, its braking would end beyond the radius: the planner's plan is returned.
    let fast = RobotState { vel: Vec2::new(1.5, 0.0), ..s };
    let mut p = GoalHold::<_, 80>::new(Dither::new(robot, 80), robot, on(0.05)).unwrap();
    let mut bare = Dither::new(robot, 80);
    let expected: Vec<Vec2> = bare.plan(&Observation { robot: fast, goal, humans: &[] }).unwrap().sequence.to_vec();
    let plan = p.plan(&Observation { robot: fast, goal, humans: &[] }).unwrap();
    assert_eq!(plan.sequence, &expected[..]);
    assert!(!p.last_step_held_goal());
}

#[test]
fn off_or_not_arrived_the_plan_passes_bit_for_bit() {
    let goal = Vec2::new(3.0, 0.0);
    for kind in KINDS {
        let robot = kind.model();
        for (cfg, start) in [
            (GoalHoldConfig::default(), RobotState { pos: goal, ..RobotState::AT_REST_ORIGIN }),
            (on(0.05), RobotState::AT_REST_ORIGIN),
        ] {
            let mut bare = Dither::new(robot, 80);
            let mut held = GoalHold::<_, 80>::new(Dither::new(robot, 80), robot, cfg).unwrap();
            for _ in 0..5 {
                let obs = Observation { robot: start, goal, humans: &[] };
                let a = bare.plan(&obs).unwrap();
                let (ac, aseq) = (a.control, a.sequence.to_vec());
                let b = held.plan(&obs).unwrap();
                assert_eq!((ac, &aseq[..]), (b.control, b.sequence));
                assert!(!held.last_step_held_goal());
            }
        }
    }
}

#[test]
fn a_real_mppi_planner_settles_with_the_hold_and_gives_way_to_a_walker() {
    let goal = Vec2::new(4.0, 0.0);
    for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
        let robot = kind.model();
        let mut cfg = MppiPlannerConfig::tuned(kind);
        cfg.mppi.samples = 200;
        cfg.horizon = HorizonMode::Receding;
        // 10 s: about 3 s to arrive, the rest at the goal.
        let bare = &mut MppiPlanner::<8, 40>::new(robot, cfg, 5);
        let (_, b_path, _) = drive(bare, robot, RobotState::AT_REST_ORIGIN, goal, &[], 100);
        let held = &mut GoalHold::<_, 40>::new(MppiPlanner::<8, 40>::new(robot, cfg, 5), robot, on(0.1)).unwrap();
        let (h_end, h_path, n) = drive(held, robot, RobotState::AT_REST_ORIGIN, goal, &[], 100);
        assert!((h_end.pos - goal).norm() <= 0.1 + 1e-6, "{kind:?}: held within the radius");
        assert!(n > 30, "{kind:?}: held {n} of 100 steps");
        assert!(h_path < b_path, "{kind:?}: path {h_path} m with the hold, {b_path} without");
        assert!(h_path < 4.6, "{kind:?}: it drove {h_path} m for a 4 m trip");
        // Someone walks across the robot's path through the goal at 1 m/s, reaching it at 10 s: the
        // robot gives way (the planner takes over before they come within the clearance),
        // comes back and stands again.
        let walker = [Human::new(Vec2::new(4.0, -10.0), Vec2::new(0.0, 1.0))];
        let p = &mut GoalHold::<_, 40>::new(MppiPlanner::<8, 40>::new(robot, cfg, 5), robot, on(0.1)).unwrap();
        let (mut s, mut min_d, mut held_after) = (RobotState::AT_REST_ORIGIN, f32::INFINITY, 0);
        for k in 0..200 {
            let now = [Human::new(walker[0].predict(k), walker[0].vel)];
            let control = p.plan(&Observation { robot: s, goal, humans: &now }).unwrap().control;
            if p.last_step_held_goal() {
                let d = (s.pos - now[0].pos).norm();
                // Standing is only chosen while it stays 0.6 m clear for 2 s.
                assert!(d >= 0.6, "{kind:?}: held {d} m from the walker");
                held_after += usize::from(k >= 130);
            }
            s = robot.step(&s, control);
            min_d = min_d.min((s.pos - walker[0].predict(k + 1)).norm());
        }
        assert!(min_d >= 0.5, "{kind:?}: came within {min_d} m of the walker");
        assert!((s.pos - goal).norm() <= 0.1 + 1e-6, "{kind:?}: back at the goal after the walker passed");
        assert!(held_after > 20, "{kind:?}: stood again once the walker had passed ({held_after} steps)");
    }
}

#[test]
fn standing_is_refused_next_to_a_human_and_bad_input_is_the_planners_answer() {
    let robot = RobotKind::Unicycle.model();
    let cfg = on(0.1);
    let goal = Vec2::zeros();
    let at_goal = RobotState::AT_REST_ORIGIN;
    let holds = |humans: &[Human]| cfg.holds(&robot, &Observation { robot: at_goal, goal, humans });
    assert!(holds(&[]));
    // A human on top of the robot, or standing 0.5 m away: not clear.
    assert!(!holds(&[Human::new(Vec2::zeros(), Vec2::zeros())]));
    assert!(!holds(&[Human::new(Vec2::new(0.5, 0.0), Vec2::zeros())]));
    // 0.7 m away, standing: clear; walking in at 1 m/s, within 0.6 m in 0.1 s: not.
    assert!(holds(&[Human::new(Vec2::new(0.7, 0.0), Vec2::zeros())]));
    assert!(!holds(&[Human::new(Vec2::new(0.7, 0.0), Vec2::new(-1.0, 0.0))]));
    // 2.5 m away walking in: within 0.6 m after 1.9 s, inside the 2 s look-ahead; 2.7 m: not.
    assert!(!holds(&[Human::new(Vec2::new(2.5, 0.0), Vec2::new(-1.0, 0.0))]));
    assert!(holds(&[Human::new(Vec2::new(2.7, 0.0), Vec2::new(-1.0, 0.0))]));
    // A non-finite velocity stands where it is; a non-finite position is nobody.
    assert!(!holds(&[Human::new(Vec2::new(0.3, 0.0), Vec2::new(f32::NAN, 0.0))]));
    assert!(holds(&[Human::new(Vec2::new(f32::NAN, 0.0), Vec2::zeros())]));
    assert!(holds(&[Human::new(Vec2::new(f32::INFINITY, 0.0), Vec2::zeros())]));
    // Non-finite robot state or goal: never held, and the planner's error passes on.
    let mut p = GoalHold::<_, 80>::new(Dither::new(robot, 80), robot, cfg).unwrap();
    let nan_state = RobotState { pos: Vec2::new(f32::NAN, 0.0), ..at_goal };
    assert!(!cfg.holds(&robot, &Observation { robot: nan_state, goal, humans: &[] }));
    assert_eq!(p.plan(&Observation { robot: nan_state, goal, humans: &[] }).err(), Some(Error::InvalidRobotState));
    let nan_goal = Vec2::new(0.0, f32::NAN);
    assert!(!cfg.holds(&robot, &Observation { robot: at_goal, goal: nan_goal, humans: &[] }));
    assert_eq!(p.plan(&Observation { robot: at_goal, goal: nan_goal, humans: &[] }).err(), Some(Error::InvalidGoal));
    assert!(!p.last_step_held_goal());
    // An overfull crowd far away changes nothing.
    let far: Vec<Human> = (0..500).map(|i| Human::new(Vec2::new(50.0 + i as f32, 0.0), Vec2::zeros())).collect();
    assert!(holds(&far));
}

#[test]
fn settings_out_of_range_are_refused_with_their_key() {
    let robot = RobotKind::DoubleIntegrator.model();
    for (cfg, err) in [
        (on(-0.1), ConfigError::GoalHoldRadius),
        (on(f32::NAN), ConfigError::GoalHoldRadius),
        (on(f32::INFINITY), ConfigError::GoalHoldRadius),
        (GoalHoldConfig { clearance_m: -1.0, ..on(0.1) }, ConfigError::GoalHoldClearance),
        (GoalHoldConfig { clearance_m: f32::NAN, ..on(0.1) }, ConfigError::GoalHoldClearance),
        (GoalHoldConfig { lookahead_steps: 0, ..on(0.1) }, ConfigError::GoalHoldLookahead),
        (GoalHoldConfig { lookahead_steps: 51, ..on(0.1) }, ConfigError::GoalHoldLookahead),
    ] {
        assert_eq!(cfg.validate(), Err(err));
        assert!(
            matches!(GoalHold::<_, 80>::new(Dither::new(robot, 80), robot, cfg), Err(Error::InvalidConfig(e)) if e == err)
        );
    }
    assert_eq!(ConfigError::GoalHoldRadius.field(), "goal_hold.radius_m");
    assert_eq!(ConfigError::GoalHoldLookahead.field(), "goal_hold.lookahead_steps");
    assert!(GoalHoldConfig::default().validate().is_ok() && !GoalHoldConfig::default().is_on());
}
