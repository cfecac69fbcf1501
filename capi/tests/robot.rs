//! The C API's robot options (`FmConfig::horizon`, `goal_hold_radius_m`, `safety_filter`,
//! `max_speed_mps`): a robot driving longer than 8 s keeps its full horizon, the options plan
//! bit for bit as the core's planners wrapped in `GoalHold` and `SafetyFiltered` do, the plan
//! reports what replaced it, and values out of range are refused.

use flowmppi::*;
use flowmppi_core::goal_hold::{GoalHold, GoalHoldConfig};
use flowmppi_core::planner::{CfmMcu, CfmPlannerConfig, MppiMcu, MppiPlanner, MppiPlannerConfig, Refinement};
use flowmppi_core::prior::Field;
use flowmppi_core::refine::mppi::HorizonMode;
use flowmppi_core::safety::{SafetyConfig, SafetyFilter, SafetyFiltered};
use flowmppi_core::{Human, Observation, Planner, Robot, RobotKind, RobotModel, RobotState, Vec2};
use std::ptr;

/// A planner in its own (heap) storage, dropped with it.
struct CPlanner {
    _words: Vec<u128>,
    p: *mut FmPlanner,
}

impl CPlanner {
    fn new(cfg: &FmConfig) -> Result<Self, FmError> {
        // SAFETY: `cfg` is valid.
        let size = unsafe { fm_planner_size(cfg) };
        let mut words = vec![0u128; size.div_ceil(16).max(1)];
        let mut p = ptr::null_mut();
        // SAFETY: the storage is valid, aligned and as large as asked; NULL model = shipped.
        let e = unsafe { fm_planner_init(words.as_mut_ptr().cast(), words.len() * 16, cfg, ptr::null(), 0, &mut p) };
        if e != FmError::Ok {
            return Err(e);
        }
        Ok(Self { _words: words, p })
    }

    fn plan(&mut self, robot: &RobotState, goal: Vec2, humans: &[Human]) -> (FmPlan, Vec<Vec2>) {
        let fm = |v: Vec2| FmVec2 { x: v.x, y: v.y };
        let hs: Vec<FmHuman> = humans.iter().map(|h| FmHuman { pos: fm(h.pos), vel: fm(h.vel) }).collect();
        let obs = FmObservation {
            robot: FmRobotState { pos: fm(robot.pos), heading: robot.heading, vel: fm(robot.vel) },
            goal: fm(goal),
            humans: hs.as_ptr(),
            human_count: hs.len(),
        };
        let mut plan = FmPlan::default();
        let mut seq = [FmVec2::default(); FM_HORIZON];
        // SAFETY: valid handle, observation, plan and sequence buffer.
        let e = unsafe { fm_planner_plan(self.p, &obs, &mut plan, seq.as_mut_ptr(), seq.len()) };
        assert_eq!(e, FmError::Ok);
        let seq = seq[..plan.sequence_len].iter().map(|u| Vec2::new(u.x, u.y)).collect();
        (plan, seq)
    }
}

impl Drop for CPlanner {
    fn drop(&mut self) {
        // SAFETY: a handle of `fm_planner_init`, de-initialised once.
        assert_eq!(unsafe { fm_planner_deinit(self.p) }, FmError::Ok);
    }
}

/// The C API's robot options, all on.
fn robot_config(planner: FmPlannerKind, dynamics: FmDynamics) -> FmConfig {
    FmConfig {
        planner: planner as u32,
        size: FmSize::Mcu as u32,
        dynamics: dynamics as u32,
        seed: 11,
        horizon: FmHorizon::Receding as u32,
        goal_hold_radius_m: 0.05,
        safety_filter: 1,
        max_speed_mps: if dynamics == FmDynamics::DoubleIntegrator { 2.0 } else { 0.0 },
        ..FmConfig::default()
    }
}

/// The same planner built from the core: the MCU configuration with a receding horizon, the
/// goal hold after it and the safety filter last.
fn core_planner(planner: FmPlannerKind, kind: RobotKind, robot: Robot) -> Box<dyn Planner> {
    let hold = GoalHoldConfig { radius_m: 0.05, ..GoalHoldConfig::default() };
    let filter = SafetyFilter::for_robot(robot, SafetyConfig { enabled: true, ..SafetyConfig::default() }).unwrap();
    let inner: Box<dyn Planner> = match planner {
        FmPlannerKind::Mppi => {
            let mut cfg = MppiPlannerConfig::mcu(kind);
            cfg.horizon = HorizonMode::Receding;
            let p: MppiMcu = MppiPlanner::new(robot, cfg, 11);
            Box::new(p)
        }
        _ => {
            let mut cfg = CfmPlannerConfig::mcu(kind, Refinement::ModeSelective);
            cfg.horizon = HorizonMode::Receding;
            let field = Field::from_blob(flowmppi_models::MLP_H128_INT8).unwrap();
            let mut slot = Box::<CfmMcu<'static>>::new_uninit();
            CfmMcu::new_in(&mut slot, field, robot, cfg, 11).unwrap();
            // SAFETY: `new_in` returned Ok, so the planner is written whole.
            Box::new(unsafe { slot.assume_init() })
        }
    };
    Box::new(SafetyFiltered::<_, FM_HORIZON>::new(GoalHold::<_, FM_HORIZON>::new(inner, robot, hold).unwrap(), filter))
}

/// A 15 s closed-loop episode (150 steps: the paper's protocol ends at 80) to a goal 3 m
/// away, with a human who crosses the robot's path and one who walks at it after it arrived.
fn humans_at(k: usize) -> Vec<Human> {
    let t = k as f32 * 0.1;
    let crossing = Human { pos: Vec2::new(1.5, -2.0 + 0.8 * t), vel: Vec2::new(0.0, 0.8) };
    let mut out = vec![crossing];
    if k >= 100 {
        // From 10 s on, someone walks from (6, 0) straight at the goal (3, 0) at 1.2 m/s.
        let s = (k - 100) as f32 * 0.1;
        out.push(Human { pos: Vec2::new(6.0 - 1.2 * s, 0.0), vel: Vec2::new(-1.2, 0.0) });
    }
    out
}

#[test]
fn robot_options_plan_as_the_core_stages_do_past_the_8_s_episode() {
    let goal = Vec2::new(3.0, 0.0);
    for (planner, dynamics, kind) in [
        (FmPlannerKind::CfmMppiStar, FmDynamics::Unicycle, RobotKind::Unicycle),
        (FmPlannerKind::Mppi, FmDynamics::DoubleIntegrator, RobotKind::DoubleIntegrator),
    ] {
        let robot = kind.model().with_max_speed(2.0);
        let mut c = CPlanner::new(&robot_config(planner, dynamics)).unwrap();
        let mut rust = core_planner(planner, kind, robot);
        let mut state = RobotState::AT_REST_ORIGIN;
        let mut held = 0;
        for k in 0..150 {
            let humans = humans_at(k);
            let (plan, seq) = c.plan(&state, goal, &humans);
            let want = rust.plan(&Observation { robot: state, goal, humans: &humans }).unwrap();
            let tag = format!("{planner:?} {dynamics:?} step {k}");
            // A receding horizon keeps its length: 80 steps for MPPI, 80 less the (up to 10)
            // observed steps of history that the CFM model sees beside its plan.
            assert!(plan.sequence_len >= FM_HORIZON - 10, "{tag}: {} steps", plan.sequence_len);
            assert_eq!(plan.sequence_len, want.sequence.len(), "{tag}");
            assert_eq!(
                (plan.control.x.to_bits(), plan.control.y.to_bits()),
                (want.control.x.to_bits(), want.control.y.to_bits()),
                "{tag}"
            );
            assert_eq!(plan.cost.to_bits(), want.cost.to_bits(), "{tag}");
            assert!(
                seq.iter()
                    .zip(want.sequence)
                    .all(|(a, b)| a.x.to_bits() == b.x.to_bits() && a.y.to_bits() == b.y.to_bits()),
                "{tag}"
            );
            let flags = (rust.last_step_held_goal() as u32 * FM_PLAN_HELD_GOAL)
                | (rust.last_step_intervened() as u32 * FM_PLAN_SAFETY_INTERVENED);
            assert_eq!(plan.flags, flags, "{tag}");
            held += (plan.flags & FM_PLAN_HELD_GOAL != 0) as u32;
            state = robot.step(&state, Vec2::new(plan.control.x, plan.control.y));
            if kind == RobotKind::DoubleIntegrator {
                assert!(state.vel.norm() <= 2.0 + 1e-5, "{tag}: the top speed holds");
            }
        }
        assert!(held >= 10, "{planner:?} {dynamics:?}: the robot arrives and holds ({held} steps)");
        assert!((state.pos - goal).norm() < 1.0, "{planner:?} {dynamics:?}: ends near the goal");
        // Whether the filter acted in this episode is the planner's business (the flags match
        // the core's either way); `the_plan_reports_a_safety_intervention_and_a_hold` forces one.
    }
}

#[test]
fn the_episode_horizon_shrinks_and_the_receding_one_does_not() {
    let goal = Vec2::new(20.0, 0.0);
    for (horizon, last) in [(FmHorizon::Episode, 1), (FmHorizon::Receding, FM_HORIZON)] {
        let cfg = FmConfig { horizon: horizon as u32, ..FmConfig::default() };
        let mut c = CPlanner::new(&cfg).unwrap();
        let mut lens = Vec::new();
        for _ in 0..90 {
            lens.push(c.plan(&RobotState::AT_REST_ORIGIN, goal, &[]).0.sequence_len);
        }
        assert_eq!(lens[0], FM_HORIZON, "{horizon:?}");
        assert_eq!(lens[79], last, "{horizon:?}");
        assert_eq!(lens[89], last, "{horizon:?}");
    }
}

#[test]
fn the_plan_reports_a_safety_intervention_and_a_hold() {
    // Standing 1 cm from the goal with nobody near: the hold brakes, flag 1.
    let cfg = robot_config(FmPlannerKind::Mppi, FmDynamics::Unicycle);
    let mut c = CPlanner::new(&cfg).unwrap();
    let (plan, seq) = c.plan(&RobotState::AT_REST_ORIGIN, Vec2::new(0.01, 0.0), &[]);
    assert_eq!(plan.flags, FM_PLAN_HELD_GOAL);
    assert_eq!((plan.control.x, plan.control.y), (0.0, 0.0));
    assert!(seq.iter().all(|u| *u == Vec2::zeros()), "the braking sequence of a robot at rest");
    // Someone 0.8 m ahead running at the standing robot: no hold (not clear), and the filter
    // replaces whatever the planner chose with an escape.
    let runner = [Human { pos: Vec2::new(0.8, 0.0), vel: Vec2::new(-2.0, 0.0) }];
    let mut c = CPlanner::new(&cfg).unwrap();
    let (plan, _) = c.plan(&RobotState::AT_REST_ORIGIN, Vec2::new(0.01, 0.0), &runner);
    assert_eq!(plan.flags, FM_PLAN_SAFETY_INTERVENED);
    // Options off: nothing replaces the plan.
    let mut c = CPlanner::new(&FmConfig::default()).unwrap();
    assert_eq!(c.plan(&RobotState::AT_REST_ORIGIN, Vec2::new(0.01, 0.0), &runner).0.flags, 0);
}

#[test]
fn robot_options_out_of_range_are_refused() {
    let base = robot_config(FmPlannerKind::CfmMppiStar, FmDynamics::DoubleIntegrator);
    let cases: [(FmConfig, FmError); 9] = [
        (FmConfig { horizon: 2, ..base }, FmError::InvalidArgument),
        (FmConfig { safety_filter: 2, ..base }, FmError::InvalidArgument),
        (FmConfig { goal_hold_radius_m: -0.1, ..base }, FmError::InvalidConfig),
        (FmConfig { goal_hold_radius_m: f32::NAN, ..base }, FmError::InvalidConfig),
        (FmConfig { goal_hold_radius_m: f32::INFINITY, ..base }, FmError::InvalidConfig),
        (FmConfig { max_speed_mps: -1.0, ..base }, FmError::InvalidConfig),
        (FmConfig { max_speed_mps: f32::NAN, ..base }, FmError::InvalidConfig),
        (FmConfig { dynamics: FmDynamics::Unicycle as u32, max_speed_mps: 2.0, ..base }, FmError::InvalidConfig),
        (
            FmConfig { dynamics: FmDynamics::SingleIntegrator as u32, max_speed_mps: 2.0, ..base },
            FmError::InvalidConfig,
        ),
    ];
    for (cfg, want) in cases {
        // SAFETY: valid config.
        assert_eq!(unsafe { fm_planner_size(&cfg) }, 0, "{cfg:?}");
        assert_eq!(CPlanner::new(&cfg).err(), Some(want), "{cfg:?}");
    }
    // No limit, spelled two ways, and a limit on the double integrator are accepted.
    for max_speed_mps in [0.0, f32::INFINITY, 1.5] {
        assert!(CPlanner::new(&FmConfig { max_speed_mps, ..base }).is_ok(), "{max_speed_mps}");
    }
}
