//! The last-resort safety filter: what it passes, what it replaces, and that it keeps a
//! planner that drives straight at people from hitting them.

use flowmppi_core::safety::{SafetyConfig, SafetyFilter, SafetyFiltered};
use flowmppi_core::{ConfigError, Error, Human, Observation, Planner, RobotKind, RobotModel, RobotState, Vec2};
use flowmppi_host::eval::baseline::StraightToGoal;

fn on() -> SafetyConfig {
    SafetyConfig { enabled: true, ..SafetyConfig::default() }
}

/// Drives `planner` (filtered or not) for 80 steps towards (8, 0) past humans moving at
/// constant velocity; returns the smallest robot–human distance and the interventions.
fn drive(kind: RobotKind, humans: &[Human], filter: Option<SafetyConfig>) -> (f32, u32) {
    let robot = kind.model();
    let straight = StraightToGoal::new(robot, 1.5, 80);
    let mut p: Box<dyn Planner> = match filter {
        Some(cfg) => Box::new(SafetyFiltered::<_, 80>::new(straight, SafetyFilter::new(kind, cfg).unwrap())),
        None => Box::new(straight),
    };
    let mut s = RobotState::AT_REST_ORIGIN;
    let (mut min_d, mut count) = (f32::INFINITY, 0);
    for k in 0..80 {
        let now: Vec<Human> = humans.iter().map(|h| Human::new(h.predict(k), h.vel)).collect();
        let plan = p.plan(&Observation { robot: s, goal: Vec2::new(8.0, 0.0), humans: &now }).unwrap();
        assert!(robot.limits().contains(plan.control));
        assert_eq!(plan.sequence[0], plan.control);
        s = robot.step(&s, plan.control);
        count += u32::from(p.last_step_intervened());
        for h in humans {
            min_d = min_d.min((s.pos - h.predict(k + 1)).norm());
        }
    }
    (min_d, count)
}

#[test]
fn a_straight_line_planner_stops_short_of_people_in_its_way() {
    for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
        // Someone standing on the line, and someone walking into it.
        let standing = [Human::new(Vec2::new(3.0, 0.0), Vec2::zeros())];
        let crossing = [Human::new(Vec2::new(3.5, -2.5), Vec2::new(0.0, 1.0))];
        for humans in [&standing[..], &crossing[..]] {
            let (bare, none) = drive(kind, humans, None);
            assert!(bare < 0.5 && none == 0, "{kind:?}: unfiltered, it hits them ({bare})");
            let (safe, n) = drive(kind, humans, Some(on()));
            assert!(safe >= 0.5, "{kind:?}: filtered, it keeps {safe} m");
            assert!(n > 0, "{kind:?}: the filter had to intervene");
        }
    }
}

#[test]
fn safe_controls_pass_unchanged_and_off_is_transparent() {
    let f = SafetyFilter::new(RobotKind::DoubleIntegrator, on()).unwrap();
    let s = RobotState { pos: Vec2::zeros(), heading: 0.0, vel: Vec2::new(1.0, 0.0) };
    let u = Vec2::new(0.5, 0.2);
    let r = f.filter(&s, &[], u);
    assert_eq!((r.control, r.intervened), (u, false));
    assert_eq!(r.clearance_m, f32::INFINITY);
    let far = [Human::new(Vec2::new(0.0, 5.0), Vec2::zeros())];
    assert!(!f.filter(&s, &far, u).intervened);
    // Off: every control passes, even a bad one towards a person right ahead.
    let off = SafetyFilter::new(RobotKind::DoubleIntegrator, SafetyConfig::default()).unwrap();
    let close = [Human::new(Vec2::new(0.4, 0.0), Vec2::zeros())];
    assert_eq!(off.filter(&s, &close, Vec2::new(2.0, 0.0)).control, Vec2::new(2.0, 0.0));
    // On, the same control is replaced by one that does better.
    let r = f.filter(&s, &close, Vec2::new(2.0, 0.0));
    assert!(r.intervened && r.control != Vec2::new(2.0, 0.0));
}

#[test]
fn someone_walking_into_a_stopped_robot_makes_it_step_aside() {
    for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
        let f = SafetyFilter::new(kind, on()).unwrap();
        let s = RobotState::AT_REST_ORIGIN;
        let walker = [Human::new(Vec2::new(1.2, 0.0), Vec2::new(-1.0, 0.0))];
        let r = f.filter(&s, &walker, Vec2::zeros());
        assert!(r.intervened, "{kind:?}");
        let robot = kind.model();
        let next = robot.step(&s, r.control);
        assert!(
            next.pos.x < 0.0 || next.vel.x < 0.0 || next.pos.y.abs() > 0.0 || next.vel.y != 0.0,
            "{kind:?} moves away"
        );
    }
}

#[test]
fn bad_input_gets_the_brake_and_bad_settings_name_their_key() {
    let f = SafetyFilter::new(RobotKind::DoubleIntegrator, on()).unwrap();
    let s = RobotState { pos: Vec2::new(f32::NAN, 0.0), heading: 0.0, vel: Vec2::new(1.0, 0.0) };
    let r = f.filter(&s, &[], Vec2::new(1.0, 1.0));
    assert!(r.intervened && r.control.iter().all(|c| c.is_finite()));
    let ok = RobotState { vel: Vec2::new(1.0, 0.0), ..RobotState::AT_REST_ORIGIN };
    let r = f.filter(&ok, &[], Vec2::new(f32::NAN, 0.0));
    assert_eq!(r.control, RobotKind::DoubleIntegrator.model().brake(&ok));
    // NaN humans are ignored, as the scene ignores them.
    let nan = [Human::new(Vec2::new(f32::NAN, 0.0), Vec2::zeros())];
    assert!(!f.filter(&ok, &nan, Vec2::new(0.1, 0.0)).intervened);
    for (cfg, e) in [
        (SafetyConfig { radius_m: -1.0, ..on() }, ConfigError::SafetyRadius),
        (SafetyConfig { lookahead_steps: 0, ..on() }, ConfigError::SafetyLookahead),
        (SafetyConfig { lookahead_steps: 500, ..on() }, ConfigError::SafetyLookahead),
        (SafetyConfig { hold_steps: 20, ..on() }, ConfigError::SafetyHold),
    ] {
        assert_eq!(cfg.validate(), Err(e));
        assert_eq!(SafetyFilter::new(RobotKind::Unicycle, cfg).err(), Some(Error::InvalidConfig(e)));
        assert!(e.field().starts_with("safety."));
    }
}
