//! The CFM planners in closed loop with an analytic prior: determinism, bad input, history.

use flowmppi_core::{
    ConfigError, Error, Human, Observation, Planner, RobotKind, RobotModel, RobotState, Vec2,
    planner::{CfmPlanner, CfmPlannerConfig, Refinement, WarmSource},
    rng::NormalMethod,
};
use flowmppi_tests::GaussianField;

type Small = CfmPlanner<GaussianField, 16, 40, 80, 4, 16>;

fn field() -> GaussianField {
    GaussianField { mean: Vec2::new(0.07, 0.07), spread: 0.03, max_len: 80 }
}

fn run(r: Refinement, warm: Option<WarmSource>, kind: RobotKind, seed: u64) -> (Vec<u32>, f32) {
    run_with(r, warm, kind, seed, NormalMethod::Polar)
}

fn run_with(
    r: Refinement,
    warm: Option<WarmSource>,
    kind: RobotKind,
    seed: u64,
    normals: NormalMethod,
) -> (Vec<u32>, f32) {
    let mut cfg = CfmPlannerConfig::reference(kind, r);
    cfg.mppi.samples = 30;
    cfg.warm = warm;
    cfg.normals = normals;
    let robot = kind.model();
    let mut p = Box::new(Small::new(field(), robot, cfg, seed).unwrap());
    let hs =
        [Human::new(Vec2::new(3.0, 3.0), Vec2::new(-0.3, -0.3)), Human::new(Vec2::new(1.0, 4.0), Vec2::new(0.2, -0.4))];
    let mut s = RobotState::AT_REST_ORIGIN;
    let mut bits = Vec::new();
    let mut min_d = f32::INFINITY;
    for t in 0..40 {
        let now: Vec<Human> = hs.iter().map(|h| Human::new(h.predict(t), h.vel)).collect();
        let plan = p.plan(&Observation { robot: s, goal: Vec2::new(6.0, 6.0), humans: &now }).unwrap();
        assert_eq!(plan.sequence.len(), 80 - t, "shrinking horizon");
        assert!(robot.limits().contains(plan.control));
        bits.extend([plan.control.x.to_bits(), plan.control.y.to_bits()]);
        s = robot.step(&s, plan.control);
        for h in &hs {
            min_d = min_d.min((s.pos - h.predict(t + 1)).norm());
        }
    }
    (bits, min_d)
}

#[test]
fn every_cfm_planner_is_deterministic_for_a_seed() {
    for r in [Refinement::None, Refinement::Joint, Refinement::ModeSelective] {
        for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
            let (a, _) = run(r, Some(WarmSource::CfmSample), kind, 5);
            let (b, _) = run(r, Some(WarmSource::CfmSample), kind, 5);
            let (c, _) = run(r, Some(WarmSource::CfmSample), kind, 6);
            assert_eq!(a, b, "{r:?} {kind:?}");
            assert_ne!(a, c, "{r:?} {kind:?}: the seed must matter");
        }
    }
}

/// `normals` reaches the planner's draws: the ziggurat plans deterministically, differently
/// from the polar method with the same seed, and as safely on this scene (each of the three
/// refinements).
#[test]
fn the_ziggurat_draws_are_the_planners_own_and_deterministic() {
    for r in [Refinement::None, Refinement::Joint, Refinement::ModeSelective] {
        let kind = RobotKind::Unicycle;
        let (a, d) = run_with(r, Some(WarmSource::CfmSample), kind, 5, NormalMethod::Ziggurat);
        let (b, _) = run_with(r, Some(WarmSource::CfmSample), kind, 5, NormalMethod::Ziggurat);
        let (p, dp) = run(r, Some(WarmSource::CfmSample), kind, 5);
        assert_eq!(a, b, "{r:?}");
        assert_ne!(a, p, "{r:?}: the method must reach the draws");
        assert!(d > 0.5 && dp > 0.5, "{r:?}: closest approach {d} (polar {dp})");
    }
}

#[test]
fn warm_start_options_and_cold_sampling_all_run() {
    let mut runs = Vec::new();
    for warm in [None, Some(WarmSource::CfmSample), Some(WarmSource::Refined)] {
        let (bits, min_d) = run(Refinement::ModeSelective, warm, RobotKind::Unicycle, 1);
        assert_eq!(bits.len(), 80);
        assert!(min_d.is_finite());
        runs.push(bits);
    }
    assert_ne!(runs[0], runs[1], "a warm start changes the plans");
    assert_ne!(runs[1], runs[2], "the warm source changes the plans");
}

/// One step of a planner with warm source `warm` after `steps` earlier steps; returns the
/// plan's sequence, the state it was planned from, and the warm start it left.
fn warm_after(
    warm: Option<WarmSource>,
    r: Refinement,
    kind: RobotKind,
    steps: usize,
) -> (Vec<Vec2>, RobotState, Vec<Vec2>) {
    let mut cfg = CfmPlannerConfig::reference(kind, r);
    cfg.mppi.samples = 30;
    cfg.warm = warm;
    let robot = kind.model();
    let mut p = Box::new(Small::new(field(), robot, cfg, 3).unwrap());
    assert!(p.warm_start().is_empty(), "nothing before the first plan");
    let hs = [Human::new(Vec2::new(2.0, 2.5), Vec2::new(-0.2, -0.3))];
    let mut s = RobotState::AT_REST_ORIGIN;
    let mut seq = Vec::new();
    let mut from = s;
    for t in 0..=steps {
        let now: Vec<Human> = hs.iter().map(|h| Human::new(h.predict(t), h.vel)).collect();
        let plan = p.plan(&Observation { robot: s, goal: Vec2::new(6.0, 6.0), humans: &now }).unwrap();
        seq = plan.sequence.to_vec();
        from = s;
        s = robot.step(&s, plan.control);
    }
    (seq, from, p.warm_start().to_vec())
}

/// The tracked point's velocities along `seq` rolled out from `s` (what `Refined` keeps).
fn rolled_out_velocities(kind: RobotKind, s: RobotState, seq: &[Vec2]) -> Vec<Vec2> {
    let robot = kind.model();
    let (mut s, mut out) = (s, Vec::new());
    let mut p = robot.tracked_point(&s);
    for u in seq {
        s = robot.step(&s, *u);
        let q = robot.tracked_point(&s);
        out.push((q - p) / flowmppi_core::DT);
        p = q;
    }
    out
}

#[test]
fn each_warm_source_keeps_what_it_says() {
    for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
        // Refined: the refined plan itself, rolled out and differenced, bit for bit.
        let (seq, from, warm) = warm_after(Some(WarmSource::Refined), Refinement::ModeSelective, kind, 2);
        assert_eq!(warm.len(), seq.len());
        assert_eq!(warm, rolled_out_velocities(kind, from, &seq), "{kind:?}: Refined keeps the refined plan");
        // CfmSample: the sample before refinement, which the refinement moved.
        let (seq, from, warm) = warm_after(Some(WarmSource::CfmSample), Refinement::ModeSelective, kind, 2);
        assert_eq!(warm.len(), seq.len());
        let refined = rolled_out_velocities(kind, from, &seq);
        let gap = warm.iter().zip(&refined).map(|(a, b)| (a - b).norm()).fold(0.0f32, f32::max);
        assert!(gap > 1e-3, "{kind:?}: CfmSample keeps the unrefined sample (gap {gap})");
        // None: nothing is kept.
        let (_, _, warm) = warm_after(None, Refinement::ModeSelective, kind, 2);
        assert!(warm.is_empty());
    }
    // Without refinement the single integrator executes the sample's velocities (inside its
    // limits), so both sources keep nearly the same sequence.
    let kind = RobotKind::SingleIntegrator;
    let (_, _, a) = warm_after(Some(WarmSource::CfmSample), Refinement::None, kind, 2);
    let (_, _, b) = warm_after(Some(WarmSource::Refined), Refinement::None, kind, 2);
    let gap = a.iter().zip(&b).map(|(a, b)| (a - b).norm()).fold(0.0f32, f32::max);
    assert!(!a.is_empty() && gap < 1e-4, "sample and executed plan agree without refinement: {gap}");
}

#[test]
fn bad_observations_are_errors_and_the_planner_recovers() {
    let kind = RobotKind::DoubleIntegrator;
    let mut p = Box::new(
        Small::new(field(), kind.model(), CfmPlannerConfig::reference(kind, Refinement::ModeSelective), 1).unwrap(),
    );
    let goal = Vec2::new(6.0, 6.0);
    let s = RobotState::AT_REST_ORIGIN;
    assert!(p.plan(&Observation { robot: s, goal, humans: &[] }).is_ok());
    let nan_robot = RobotState { heading: f32::NAN, ..s };
    assert_eq!(p.plan(&Observation { robot: nan_robot, goal, humans: &[] }).unwrap_err(), Error::InvalidRobotState);
    assert_eq!(
        p.plan(&Observation { robot: s, goal: Vec2::new(f32::INFINITY, 0.0), humans: &[] }).unwrap_err(),
        Error::InvalidGoal
    );
    // A finite but absurd velocity overflows the guidance: an error, after which the planner
    // starts cold and plans again (the fuzzer found it stuck on the bad history once).
    let wild = RobotState { vel: Vec2::new(1e30, -1e30), ..s };
    assert_eq!(p.plan(&Observation { robot: wild, goal, humans: &[] }).unwrap_err(), Error::NonFiniteInput);
    assert!(p.plan(&Observation { robot: s, goal, humans: &[] }).is_ok(), "recovers after the error");
    // A human exactly on the robot, NaN humans, and more humans than capacity: still a plan.
    let mut crowd = vec![Human::new(Vec2::zeros(), Vec2::zeros()), Human::new(Vec2::new(f32::NAN, 1.0), Vec2::zeros())];
    crowd.extend((0..40).map(|i| Human::new(Vec2::new(i as f32 * 0.3, 2.0), Vec2::new(0.0, -0.5))));
    let plan = p.plan(&Observation { robot: s, goal, humans: &crowd }).unwrap();
    assert!(plan.control.x.is_finite() && plan.control.y.is_finite());
    assert_eq!(p.scene().report().invalid_position, 1);
    assert_eq!(p.scene().humans().len(), 16);
}

#[test]
fn a_field_too_big_for_the_scratch_is_refused() {
    struct Greedy;
    impl flowmppi_core::prior::VelocityField for Greedy {
        fn max_len(&self) -> usize {
            80
        }
        fn scratch_len(&self, _: usize) -> usize {
            1000
        }
        fn eval_batch(
            &self,
            _: &[Vec2],
            _: usize,
            _: Vec2,
            _: f32,
            _: &mut [Vec2],
            _: &mut [f32],
        ) -> Result<(), Error> {
            Ok(())
        }
    }
    let kind = RobotKind::Unicycle;
    let r = CfmPlanner::<Greedy, 4, 8, 80, 2, 16>::new(
        Greedy,
        kind.model(),
        CfmPlannerConfig::reference(kind, Refinement::None),
        0,
    );
    assert_eq!(r.err(), Some(Error::BufferTooSmall));
    let mut slot = Box::new_uninit();
    let r = CfmPlanner::<Greedy, 4, 8, 80, 2, 16>::new_in(
        &mut slot,
        Greedy,
        kind.model(),
        CfmPlannerConfig::reference(kind, Refinement::None),
        0,
    );
    assert_eq!(r.err(), Some(Error::BufferTooSmall));
}

/// A planner built in place plans exactly as one built by value, and refuses what `new`
/// refuses.
#[test]
fn a_planner_built_in_place_equals_one_built_by_value() {
    let kind = RobotKind::DoubleIntegrator;
    let mut cfg = CfmPlannerConfig::reference(kind, Refinement::ModeSelective);
    cfg.mppi.samples = 30;
    let mut by_value = Box::new(Small::new(field(), kind.model(), cfg.clone(), 3).unwrap());
    let mut slot = Box::new_uninit();
    let in_place = Small::new_in(&mut slot, field(), kind.model(), cfg.clone(), 3).unwrap();
    let humans = [Human::new(Vec2::new(2.0, 2.5), Vec2::new(-0.2, -0.3))];
    let mut s = RobotState::AT_REST_ORIGIN;
    for t in 0..5 {
        let now: Vec<Human> = humans.iter().map(|h| Human::new(h.predict(t), h.vel)).collect();
        let obs = Observation { robot: s, goal: Vec2::new(6.0, 6.0), humans: &now };
        let a = by_value.plan(&obs).unwrap().control;
        let b = in_place.plan(&obs).unwrap().control;
        assert_eq!((a.x.to_bits(), a.y.to_bits()), (b.x.to_bits(), b.y.to_bits()), "step {t}");
        s = kind.model().step(&s, a);
    }
    cfg.sampler.history = 99;
    let mut slot = Box::new_uninit();
    assert_eq!(
        Small::new_in(&mut slot, field(), kind.model(), cfg, 3).err(),
        Some(Error::InvalidConfig(ConfigError::History))
    );
}

/// With an arrival speed the samples reach the goal early and hold still for the rest of the
/// horizon; with 0 (the reference) they span the whole horizon.
#[test]
fn arrival_speed_shortens_the_samples_and_holds_still_after() {
    let kind = RobotKind::SingleIntegrator;
    let goal = Vec2::new(3.0, 0.0);
    let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal, humans: &[] };
    let plan_with = |speed: f32| {
        let mut cfg = CfmPlannerConfig::reference(kind, Refinement::None);
        cfg.arrival_speed = speed;
        let mut p = Box::new(Small::new(field(), kind.model(), cfg, 2).unwrap());
        let plan = p.plan(&obs).unwrap();
        plan.sequence.to_vec()
    };
    // 3 m at 1 m/s: 30 steps of motion, then 50 of zero velocity.
    let early = plan_with(1.0);
    assert_eq!(early.len(), 80, "the horizon itself is unchanged");
    assert!(early[..30].iter().all(|u| u.norm() > 0.0));
    assert!(early[30..].iter().all(|u| *u == Vec2::zeros()), "holds still after arriving");
    // Far too fast: at least MIN_SAMPLE_STEPS of motion.
    let fast = plan_with(1000.0);
    let moving = fast.iter().take_while(|u| u.norm() > 0.0).count();
    assert_eq!(moving, flowmppi_core::planner::MIN_SAMPLE_STEPS);
    let reference = plan_with(0.0);
    assert!(reference.iter().all(|u| u.norm() > 0.0), "the reference spans the horizon");
    let mut cfg = CfmPlannerConfig::reference(kind, Refinement::None);
    cfg.arrival_speed = f32::NAN;
    assert_eq!(cfg.validate(), Err(flowmppi_core::ConfigError::ArrivalSpeed));
}

/// Diverse mode selection refines other candidates than the K* lowest scores, plans
/// deterministically, and with a separation of 0 is the reference.
#[test]
fn diverse_modes_differ_from_the_lowest_scores_and_zero_is_the_reference() {
    let kind = RobotKind::DoubleIntegrator;
    let humans = [Human::new(Vec2::new(1.5, 1.5), Vec2::new(-0.2, -0.2))];
    let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(6.0, 6.0), humans: &humans };
    let run = |sep: f32| {
        let mut cfg = CfmPlannerConfig::reference(kind, Refinement::ModeSelective);
        cfg.mppi.samples = 20;
        cfg.diversity_m = sep;
        let mut p = Box::new(Small::new(GaussianField { spread: 0.3, ..field() }, kind.model(), cfg, 4).unwrap());
        let u = p.plan(&obs).unwrap().control;
        let mut modes: Vec<usize> = p.modes().mode_costs().map(|(i, _)| i).collect();
        modes.sort_unstable();
        (modes, u.x.to_bits(), u.y.to_bits())
    };
    let reference = run(0.0);
    assert_eq!(reference.0.len(), 4);
    let diverse = run(3.0);
    assert_eq!(diverse.0.len(), 4, "as many modes as K*");
    assert_ne!(diverse.0, reference.0, "a 3 m separation (two of the lowest four are 2.8 m apart) picks other modes");
    assert_eq!(run(3.0), diverse, "deterministic");
}

/// One planner stepped 12 times through a small crowd, every step under a fresh budget from
/// `budget`; the control bits, and per step (flow steps run, modes refined, cut).
fn run_within(
    kind: RobotKind,
    diverse: bool,
    mut budget: impl FnMut() -> Box<dyn flowmppi_core::budget::Budget>,
) -> (Vec<u32>, Vec<(usize, usize, bool)>) {
    let mut cfg = CfmPlannerConfig::reference(kind, Refinement::ModeSelective);
    cfg.mppi.samples = 30;
    cfg.diversity_m = if diverse { 0.5 } else { 0.0 };
    let robot = kind.model();
    let mut p = Box::new(Small::new(field(), robot, cfg, 3).unwrap());
    let hs = [Human::new(Vec2::new(3.0, 3.0), Vec2::new(-0.3, -0.3))];
    let (mut s, mut bits, mut work) = (RobotState::AT_REST_ORIGIN, Vec::new(), Vec::new());
    for t in 0..12 {
        let now: Vec<Human> = hs.iter().map(|h| Human::new(h.predict(t), h.vel)).collect();
        let obs = Observation { robot: s, goal: Vec2::new(6.0, 6.0), humans: &now };
        let mut b = budget();
        let plan = p.plan_within(&obs, &mut *b).unwrap();
        assert!(robot.limits().contains(plan.control));
        assert_eq!(plan.sequence.len(), 80 - t);
        let u = plan.control;
        bits.extend([u.x.to_bits(), u.y.to_bits()]);
        work.push((p.sampler().flow_steps(), p.modes().modes(), p.last_step_cut()));
        s = robot.step(&s, u);
    }
    (bits, work)
}

#[test]
fn an_unlimited_budget_changes_nothing_and_a_small_one_cuts_in_order() {
    use flowmppi_core::budget::{Unlimited, WorkBudget};
    for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
        for diverse in [false, true] {
            // plan() is plan_within(Unlimited): the same bits as the plain loop of `run`.
            let (free, work) = run_within(kind, diverse, || Box::new(Unlimited));
            // Cold 9 flow steps at the first step, warm 7 after; 4 modes; nothing cut.
            assert_eq!(work[0], (9, 4, false), "{kind:?}");
            assert!(work[1..].iter().all(|w| *w == (7, 4, false)), "{kind:?} {work:?}");
            // Three flow steps' worth of evaluations (40 samples each): the sampling is cut,
            // the modes are not.
            let (cut, work) = run_within(kind, diverse, || Box::new(WorkBudget::new(120, 1000)));
            assert!(work.iter().all(|w| *w == (3, 4, true)), "{kind:?} {work:?}");
            assert_ne!(free, cut, "a cut must change the plan");
            // Two modes' rollouts (30 each): every flow step, two modes.
            let (_, work) = run_within(kind, diverse, || Box::new(WorkBudget::new(1000, 60)));
            assert_eq!(work[0], (9, 2, true), "{kind:?}");
            assert!(work[1..].iter().all(|w| *w == (7, 2, true)), "{kind:?} {work:?}");
            // The least a step does: one flow step, one mode.
            let (_, work) = run_within(kind, diverse, || Box::new(WorkBudget::new(0, 0)));
            assert!(work.iter().all(|w| *w == (1, 1, true)), "{kind:?} {work:?}");
            // A budget that is exactly the schedule cuts nothing.
            let (same, work) = run_within(kind, diverse, || Box::new(WorkBudget::new(9 * 40, 4 * 30)));
            assert_eq!(same, free);
            assert!(work.iter().all(|w| !w.2));
        }
    }
}

/// The adaptive warm start ([`CfmPlannerConfig::restart_clearance_m`]): a human standing on
/// the previous plan makes the next step sample cold; a far one, or a clearance of 0, leaves
/// the step as the reference plans it, bit for bit.
#[test]
fn a_warm_start_that_runs_into_a_human_restarts_cold_and_only_then() {
    for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
        let robot = kind.model();
        let goal = Vec2::new(6.0, 6.0);
        // Step 0 in an empty scene; step 1 with `human`. Returns step 1's control bits and
        // whether it restarted.
        let run = |clearance: f32, human: Option<Vec2>| {
            let mut cfg = CfmPlannerConfig::reference(kind, Refinement::ModeSelective);
            cfg.mppi.samples = 20;
            cfg.restart_clearance_m = clearance;
            cfg.restart_steps = 20;
            let mut p = Box::new(Small::new(field(), robot, cfg, 9).unwrap());
            let s0 = RobotState::AT_REST_ORIGIN;
            let u0 = p.plan(&Observation { robot: s0, goal, humans: &[] }).unwrap().control;
            assert!(!p.restarted(), "the first step is cold anyway, not a restart");
            let s1 = robot.step(&s0, u0);
            // Where the shifted previous plan puts the tracked point after 1 s.
            let warm = p.warm_start().to_vec();
            let on_plan = warm[1..11].iter().fold(robot.tracked_point(&s1), |q, v| q + v * 0.1);
            let humans: Vec<Human> = human.map(|h| Human::new(h, Vec2::zeros())).into_iter().collect();
            let u1 = p.plan(&Observation { robot: s1, goal, humans: &humans }).unwrap().control;
            assert_eq!(p.last_step_restarted(), p.restarted(), "the trait reports what the planner did");
            ((u1.x.to_bits(), u1.y.to_bits()), p.restarted(), on_plan)
        };
        let (_, _, on_plan) = run(0.0, None);
        let (reference, restarted, _) = run(0.0, Some(on_plan));
        assert!(!restarted, "{kind:?}: a clearance of 0 never restarts");
        let (hit, restarted, _) = run(0.5, Some(on_plan));
        assert!(restarted, "{kind:?}: a human on the previous plan 1 s ahead restarts");
        {
            let mut cfg = CfmPlannerConfig::reference(kind, Refinement::ModeSelective);
            cfg.mppi.samples = 20;
            cfg.restart_clearance_m = 0.5;
            let mut p = Box::new(Small::new(field(), robot, cfg, 9).unwrap());
            let s0 = RobotState::AT_REST_ORIGIN;
            let u0 = p.plan(&Observation { robot: s0, goal, humans: &[] }).unwrap().control;
            let human = [Human::new(on_plan, Vec2::zeros())];
            p.plan(&Observation { robot: robot.step(&s0, u0), goal, humans: &human }).unwrap();
            assert!(p.last_step_restarted());
            p.reset(9);
            assert!(!p.last_step_restarted(), "{kind:?}: a reset forgets the last step's restart");
        }
        assert_ne!(hit, reference, "{kind:?}: the restarted step samples cold");
        assert_eq!(run(0.5, Some(on_plan)).0, hit, "{kind:?}: deterministic");
        let far = on_plan + Vec2::new(20.0, -20.0);
        let (clear, restarted, _) = run(0.5, Some(far));
        assert!(!restarted, "{kind:?}: a human 28 m off the plan does not restart");
        assert_eq!(clear, run(0.0, Some(far)).0, "{kind:?}: without a restart the step is the reference's");
    }
}

#[test]
fn a_bad_restart_setting_is_refused_by_name() {
    for (clearance, steps) in [(-0.1, 20), (f32::NAN, 20), (f32::INFINITY, 20), (0.5, 0)] {
        let mut cfg = CfmPlannerConfig::reference(RobotKind::Unicycle, Refinement::ModeSelective);
        cfg.restart_clearance_m = clearance;
        cfg.restart_steps = steps;
        let e = cfg.validate().unwrap_err();
        assert!(matches!(e, ConfigError::RestartClearance | ConfigError::RestartSteps), "{clearance} {steps}: {e:?}");
        assert!(e.field().starts_with("warm.restart_"), "{e}");
    }
}

/// The kept plan ([`CfmPlannerConfig::keep_previous_plan`]): the first step has nothing to
/// keep and plans as without it; from the second step on the last candidate is the previous
/// plan shifted one step; when it wins the next warm start is the last one shifted; the trait
/// reports it, and a reset forgets it. Off, the last candidate is a guided sample.
#[test]
fn the_previous_plan_is_kept_as_the_last_candidate() {
    const S: usize = 40;
    let goal = Vec2::new(6.0, 6.0);
    for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
        let robot = kind.model();
        for (r, diversity) in [
            (Refinement::ModeSelective, 0.0),
            (Refinement::ModeSelective, 0.5),
            (Refinement::Joint, 0.0),
            (Refinement::None, 0.0),
        ] {
            let planner = |keep: bool| {
                let mut cfg = CfmPlannerConfig::reference(kind, r);
                cfg.mppi.samples = 20;
                cfg.diversity_m = diversity;
                cfg.keep_previous_plan = keep;
                Box::new(Small::new(field(), robot, cfg, 3).unwrap())
            };
            let (mut on, mut off) = (planner(true), planner(false));
            let mut s = RobotState::AT_REST_ORIGIN;
            let obs = |s| Observation { robot: s, goal, humans: &[] };
            let first = on.plan(&obs(s)).unwrap();
            let (u0, plan0) = (first.control, first.sequence.to_vec());
            assert_eq!(off.plan(&obs(s)).unwrap().control, u0, "{kind:?} {r:?}: nothing to keep at the first step");
            assert!(!on.kept_previous_plan() && !on.last_step_kept_plan(), "{kind:?} {r:?}");
            s = robot.step(&s, u0);
            let (mut plan, mut warm) = (plan0, on.warm_start().to_vec());
            let mut won = 0;
            for t in 1..30 {
                let step = on.plan(&obs(s)).unwrap();
                let (u, seq) = (step.control, step.sequence.to_vec());
                let h = plan.len() - 1;
                let kept = on.sample_controls(S - 1).unwrap();
                assert_eq!(kept.len(), h, "{kind:?} {r:?} step {t}");
                assert_eq!(kept, &plan[1..], "{kind:?} {r:?} step {t}: the last candidate is the last plan, shifted");
                assert_eq!(on.last_step_kept_plan(), on.kept_previous_plan(), "the trait reports what the planner did");
                if on.kept_previous_plan() {
                    won += 1;
                    let shifted: Vec<Vec2> = (0..h).map(|k| warm[(k + 1).min(warm.len() - 1)]).collect();
                    assert_eq!(on.warm_start(), &shifted[..], "{kind:?} {r:?} step {t}: the warm start goes on");
                }
                plan = seq;
                warm = on.warm_start().to_vec();
                s = robot.step(&s, u);
            }
            if r == Refinement::ModeSelective {
                assert!(won > 0, "{kind:?} {r:?} {diversity}: an empty scene's last plan wins again sometimes");
            }
            off.plan(&obs(robot.step(&RobotState::AT_REST_ORIGIN, u0))).unwrap();
            assert!(!off.kept_previous_plan(), "{kind:?} {r:?}: off, nothing is kept");
            on.reset(3);
            assert!(!on.last_step_kept_plan(), "{kind:?} {r:?}: a reset forgets the kept plan");
            assert_eq!(on.plan(&obs(RobotState::AT_REST_ORIGIN)).unwrap().control, u0, "after a reset, a first step");
            assert!(!on.kept_previous_plan());
        }
    }
}

/// The braking plan ([`CfmPlannerConfig::keep_braking_plan`]): at every step, the first one
/// too, the last candidate (the one before it beside the kept plan) is the robot's brake
/// control rolled out from where it is; it can win, and then the plan starts braking and the
/// next warm start is its tracked point's velocities; a reset forgets that it won. Off, no
/// candidate is the braking plan.
#[test]
fn a_braking_plan_is_kept_among_the_candidates() {
    const S: usize = 40;
    let braking = |robot: &flowmppi_core::Robot, s: RobotState, h: usize| {
        let mut x = s;
        let mut out = Vec::new();
        for _ in 0..h {
            let u = robot.brake(&x);
            out.push(u);
            x = robot.step(&x, u);
        }
        out
    };
    for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
        let robot = kind.model();
        for (r, keep) in [
            (Refinement::None, false),
            (Refinement::ModeSelective, false),
            (Refinement::ModeSelective, true),
            (Refinement::Joint, true),
        ] {
            let planner = |brake: bool| {
                let mut cfg = CfmPlannerConfig::reference(kind, r);
                cfg.mppi.samples = 20;
                cfg.keep_previous_plan = keep;
                cfg.keep_braking_plan = brake;
                Box::new(Small::new(field(), robot, cfg, 3).unwrap())
            };
            let (mut on, mut off) = (planner(true), planner(false));
            let slot = S - 1 - usize::from(keep);
            // The robot is at its goal (the double integrator moving away from it), a human
            // standing ahead: stopping is the cheapest plan here.
            let goal = Vec2::new(0.0, 0.0);
            let mut s = RobotState { pos: goal, heading: 0.0, vel: Vec2::new(0.8, 0.0) };
            if kind == RobotKind::Unicycle {
                s.vel = Vec2::zeros();
            }
            let humans = [Human::new(Vec2::new(1.5, 0.0), Vec2::zeros())];
            let mut won = 0;
            for t in 0..20 {
                let obs = Observation { robot: s, goal, humans: &humans };
                let step = on.plan(&obs).unwrap();
                let (u, seq) = (step.control, step.sequence.to_vec());
                let h = seq.len();
                let want = braking(&robot, s, h);
                assert_eq!(on.sample_controls(slot).unwrap(), &want[..], "{kind:?} {r:?} {keep} step {t}");
                assert!(!off.plan(&obs).unwrap().control.x.is_nan());
                assert!(!off.braking_plan_won(), "{kind:?} {r:?}: off, no braking plan");
                assert_eq!(
                    on.last_step_braking_plan(),
                    on.braking_plan_won(),
                    "the trait reports what the planner did"
                );
                if on.braking_plan_won() {
                    won += 1;
                    if r == Refinement::None {
                        assert_eq!(seq, want, "{kind:?} step {t}: the winning braking plan is executed as it is");
                    }
                    let mut x = s;
                    let mut p = robot.tracked_point(&x);
                    let mut v = Vec::new();
                    for c in &want {
                        x = robot.step(&x, *c);
                        v.push((robot.tracked_point(&x) - p) / flowmppi_core::DT);
                        p = robot.tracked_point(&x);
                    }
                    assert_eq!(
                        on.warm_start(),
                        &v[..],
                        "{kind:?} {r:?} step {t}: the warm start is the braking plan's"
                    );
                }
                s = robot.step(&s, u);
            }
            if r == Refinement::None {
                assert!(won > 0, "{kind:?} {r:?} {keep}: standing at the goal, the braking plan wins");
            }
            on.reset(3);
            assert!(!on.braking_plan_won() && !on.last_step_braking_plan(), "{kind:?} {r:?}: a reset forgets it");
        }
    }
}

/// The goal plan ([`CfmPlannerConfig::goal_plan_speed`]): at every step, the candidate before
/// the kept and braking plans' places is the robot's closed-loop tracking of its tracked point
/// going straight to the goal at the configured speed, landing on it and holding still; it can
/// win, and then the next warm start is its tracked point's velocities; a reset forgets that it
/// won. Off, no candidate is the goal plan; a negative or non-finite speed is refused by name.
#[test]
fn a_goal_plan_is_kept_among_the_candidates() {
    const S: usize = 40;
    const SPEED: f32 = 1.2;
    let dt = flowmppi_core::DT;
    let straight = |robot: &flowmppi_core::Robot, s: RobotState, goal: Vec2, h: usize| {
        let mut p = robot.tracked_point(&s);
        let mut v = Vec::new();
        for _ in 0..h {
            let r = goal - p;
            let d = r.norm();
            let w = if d > SPEED * dt { r * (SPEED / d) } else { r / dt };
            p += w * dt;
            v.push(w);
        }
        let mut c = vec![Vec2::zeros(); h];
        robot.track(&s, &v, &mut c).unwrap();
        (c, p)
    };
    for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
        let robot = kind.model();
        for (r, keep, brake) in [
            (Refinement::None, false, false),
            (Refinement::None, true, true),
            (Refinement::ModeSelective, true, false),
            (Refinement::Joint, false, true),
        ] {
            let planner = |speed: f32| {
                let mut cfg = CfmPlannerConfig::reference(kind, r);
                cfg.mppi.samples = 20;
                cfg.keep_previous_plan = keep;
                cfg.keep_braking_plan = brake;
                cfg.goal_plan_speed = speed;
                Box::new(Small::new(field(), robot, cfg, 3).unwrap())
            };
            let (mut on, mut off) = (planner(SPEED), planner(0.0));
            let slot = S - 1 - usize::from(keep) - usize::from(brake);
            // The goal lies behind the robot and to its left, past a human standing well aside:
            // the field's samples head the other way, the goal plan goes straight there.
            let goal = Vec2::new(-3.0, 2.0);
            let mut s = RobotState::AT_REST_ORIGIN;
            let humans = [Human::new(Vec2::new(2.0, -4.0), Vec2::zeros())];
            let mut won = 0;
            for t in 0..20 {
                let obs = Observation { robot: s, goal, humans: &humans };
                let step = on.plan(&obs).unwrap();
                let (u, seq) = (step.control, step.sequence.to_vec());
                let (want, end) = straight(&robot, s, goal, seq.len());
                assert_eq!(on.sample_controls(slot).unwrap(), &want[..], "{kind:?} {r:?} step {t}");
                if seq.len() >= 40 {
                    assert!((end - goal).norm() < 1e-4, "{kind:?} step {t}: the tracked point lands on the goal");
                }
                assert!(!off.plan(&obs).unwrap().control.x.is_nan());
                assert!(!off.goal_plan_won(), "{kind:?} {r:?}: off, no goal plan");
                assert_eq!(on.last_step_goal_plan(), on.goal_plan_won(), "the trait reports what the planner did");
                if on.goal_plan_won() {
                    won += 1;
                    if r == Refinement::None {
                        assert_eq!(seq, want, "{kind:?} step {t}: the winning goal plan is executed as it is");
                    }
                    let mut x = s;
                    let mut v = Vec::new();
                    for c in &want {
                        let p = robot.tracked_point(&x);
                        x = robot.step(&x, *c);
                        v.push((robot.tracked_point(&x) - p) / dt);
                    }
                    assert_eq!(on.warm_start(), &v[..], "{kind:?} {r:?} step {t}: the warm start is the goal plan's");
                }
                s = robot.step(&s, u);
            }
            if r == Refinement::None {
                assert!(won > 0, "{kind:?} {r:?} {keep} {brake}: with the way clear, the straight plan wins");
            }
            on.reset(3);
            assert!(!on.goal_plan_won(), "{kind:?} {r:?}: a reset forgets it");
        }
    }
    for bad in [-0.5, f32::NAN, f32::INFINITY] {
        let mut cfg = CfmPlannerConfig::reference(RobotKind::Unicycle, Refinement::ModeSelective);
        cfg.goal_plan_speed = bad;
        assert_eq!(cfg.validate(), Err(ConfigError::GoalPlanSpeed), "{bad}");
        assert_eq!(ConfigError::GoalPlanSpeed.field(), "refine.goal_plan_speed");
        let e = Small::new(field(), RobotKind::Unicycle.model(), cfg, 3).err();
        assert_eq!(e, Some(Error::InvalidConfig(ConfigError::GoalPlanSpeed)), "{bad}");
    }
}
