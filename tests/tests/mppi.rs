//! MPPI: it optimises, it avoids, and its one-pass mean equals the stored-sample softmax.

#![allow(clippy::needless_range_loop)] // index loops mirror the maths here

use flowmppi_core::{
    ControlLimits, Human, Observation, Planner, Robot, RobotKind, RobotModel, RobotState, Scene, Vec2,
    planner::{MppiPlanner, MppiPlannerConfig},
    refine::cost::CostParams,
    refine::mppi::{HorizonMode, ModeSelectiveMppi, Mppi, MppiParams},
    rng::{Gaussian, NormalMethod},
    scene::Prediction,
};

fn scene(humans: &[Human], goal: Vec2) -> Scene<8> {
    Scene::from_observation(&Observation { robot: RobotState::AT_REST_ORIGIN, goal, humans }).unwrap()
}

#[test]
fn mppi_lowers_the_cost_on_a_convex_problem() {
    let m = RobotKind::SingleIntegrator.model();
    let s = Prediction::<8, 30>::from_scene(&scene(&[], Vec2::new(3.0, 1.0)));
    let cost = CostParams::default();
    let params = MppiParams { samples: 300, sigma: Vec2::new(0.5, 0.5), ..MppiParams::default() };
    let mut seq = [Vec2::zeros(); 30];
    let mut mppi = Mppi::<30>::new();
    let mut rng = Gaussian::new(3);
    let mut c = cost.rollout_cost(&m, &s, &seq, Vec2::zeros());
    let c0 = c;
    for _ in 0..10 {
        mppi.optimize(&m, &s, &cost, &params, &mut rng, Vec2::zeros(), &mut seq).unwrap();
        let c1 = cost.rollout_cost(&m, &s, &seq, Vec2::zeros());
        assert!(c1 <= c + 0.05 * c0, "cost rose from {c} to {c1}");
        c = c1;
    }
    assert!(c < 0.6 * c0, "cost {c0} → {c}");
}

#[test]
fn mppi_planner_steers_round_a_static_human() {
    for kind in [RobotKind::SingleIntegrator, RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
        let robot = kind.model();
        let mut cfg = MppiPlannerConfig::reference(kind);
        cfg.mppi.samples = 400;
        let mut p = MppiPlanner::<8, 80>::new(robot, cfg, 11);
        let human = [Human::new(Vec2::new(2.0, 2.0), Vec2::zeros())];
        let goal = Vec2::new(4.0, 4.0);
        let mut s = RobotState::AT_REST_ORIGIN;
        let mut min_d = f32::INFINITY;
        for _ in 0..80 {
            let plan = p.plan(&Observation { robot: s, goal, humans: &human }).unwrap();
            s = robot.step(&s, plan.control);
            min_d = min_d.min((s.pos - human[0].pos).norm());
        }
        assert!(min_d > 0.5, "{kind:?}: came within {min_d} m of the human");
        assert!((s.pos - goal).norm() < 1.0, "{kind:?}: ended {} m from the goal", (s.pos - goal).norm());
    }
}

/// One MPPI sample around `nominal`, drawn in the documented order (step by step, x then y).
fn perturbed(nominal: &[Vec2], params: &MppiParams, lim: ControlLimits, rng: &mut Gaussian) -> Vec<Vec2> {
    nominal
        .iter()
        .map(|n| {
            let e = Vec2::new(rng.standard(), rng.standard());
            lim.clamp(n + params.sigma.component_mul(&e))
        })
        .collect()
}

#[test]
fn one_pass_mean_equals_the_stored_softmax() {
    let robot = RobotKind::Unicycle.model();
    let hs = [Human::new(Vec2::new(1.0, 0.2), Vec2::new(-0.3, 0.0)), Human::new(Vec2::new(0.5, -0.6), Vec2::zeros())];
    let s = Prediction::<8, 25>::from_scene(&scene(&hs, Vec2::new(4.0, 0.0)));
    let cost = CostParams::default();
    let params = MppiParams { samples: 500, ..MppiParams::default() };
    let nominal: Vec<Vec2> = (0..25).map(|t| Vec2::new(0.8, 0.1 * (t as f32 * 0.3).sin())).collect();
    let mut seq = nominal.clone();
    Mppi::<25>::new().optimize(&robot, &s, &cost, &params, &mut Gaussian::new(99), Vec2::zeros(), &mut seq).unwrap();

    // Reference: store every sample, in the documented draw order (sample, step, x then y).
    let mut rng = Gaussian::new(99);
    let lim = robot.limits();
    let mut samples = Vec::new();
    let mut costs = Vec::new();
    for _ in 0..params.samples {
        let u = perturbed(&nominal, &params, lim, &mut rng);
        costs.push(cost.rollout_cost(&robot, &s, &u, Vec2::zeros()) as f64);
        samples.push(u);
    }
    let min = costs.iter().cloned().fold(f64::INFINITY, f64::min);
    let w: Vec<f64> = costs.iter().map(|c| (-(c - min) / params.lambda as f64).exp()).collect();
    let total: f64 = w.iter().sum();
    for t in 0..25 {
        let mut m = [0.0f64; 2];
        for (k, u) in samples.iter().enumerate() {
            m[0] += w[k] * u[t].x as f64 / total;
            m[1] += w[k] * u[t].y as f64 / total;
        }
        assert!(
            (seq[t].x as f64 - m[0]).abs() < 1e-5 && (seq[t].y as f64 - m[1]).abs() < 1e-5,
            "t {t}: {:?} vs {m:?}",
            seq[t]
        );
    }
}

/// The batched update (LANES rollouts at a time) equals, bit for bit, the sample-at-a-time
/// fold the module documents, for sample counts on and off a multiple of the lane count, for
/// every robot, and leaves the generator in the same state.
#[test]
fn batched_update_equals_the_one_sample_fold_bit_for_bit() {
    let hs = [
        Human::new(Vec2::new(1.0, 0.2), Vec2::new(-0.3, 0.0)),
        Human::new(Vec2::new(0.5, -0.6), Vec2::zeros()),
        Human::new(Vec2::new(2.0, 0.4), Vec2::new(-0.5, 0.1)),
    ];
    let s = Prediction::<8, 25>::from_scene(&scene(&hs, Vec2::new(4.0, 0.0)));
    let cost = CostParams::default();
    for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator, RobotKind::SingleIntegrator] {
        let robot = kind.model();
        let lim = robot.limits();
        for samples in [1usize, 7, 8, 13, 16, 61] {
            // A wide temperature, so that many samples carry weight and the fold order shows.
            let params =
                MppiParams { samples, lambda: 20.0, sigma: MppiParams::sigma_for(kind), ..MppiParams::default() };
            let nominal: Vec<Vec2> = (0..25).map(|t| Vec2::new(0.8, 0.1 * (t as f32 * 0.3).sin())).collect();
            let mut seq = nominal.clone();
            let mut rng = Gaussian::new(41);
            let ub = Vec2::new(0.2, -0.1);
            Mppi::<25>::new().optimize(&robot, &s, &cost, &params, &mut rng, ub, &mut seq).unwrap();

            let mut r = Gaussian::new(41);
            let expf = |x: f32| flowmppi_core::math::lanes::expf::<1>(&[x])[0]; // libm's expf
            let inv_lambda = 1.0 / params.lambda;
            let (mut min_cost, mut wsum) = (f32::INFINITY, 0.0f32);
            let mut acc = [Vec2::zeros(); 25];
            for _ in 0..samples {
                let u = perturbed(&nominal, &params, lim, &mut r);
                let c = cost.rollout_cost(&robot, &s, &u, ub);
                let w = if c < min_cost {
                    let f = if min_cost.is_finite() { expf(-(min_cost - c) * inv_lambda) } else { 0.0 };
                    wsum *= f;
                    acc.iter_mut().for_each(|a| *a *= f);
                    min_cost = c;
                    1.0
                } else {
                    expf(-(c - min_cost) * inv_lambda)
                };
                wsum += w;
                acc.iter_mut().zip(&u).for_each(|(a, u)| *a += u * w);
            }
            for t in 0..25 {
                let want = lim.clamp(acc[t] * (1.0 / wsum));
                assert_eq!(
                    (seq[t].x.to_bits(), seq[t].y.to_bits()),
                    (want.x.to_bits(), want.y.to_bits()),
                    "{kind:?} samples {samples} t {t}"
                );
            }
            assert_eq!(rng.standard().to_bits(), r.standard().to_bits(), "{kind:?} samples {samples}: generator state");
        }
    }
}

#[test]
fn mode_selective_mppi_returns_the_cheapest_refined_mode() {
    let robot = RobotKind::SingleIntegrator.model();
    let hs = [Human::new(Vec2::new(3.0, 0.0), Vec2::zeros())];
    let s = Prediction::<8, 60>::from_scene(&scene(&hs, Vec2::new(6.0, 0.0)));
    let cost = CostParams::default();
    let params = MppiParams { samples: 100, sigma: Vec2::new(0.3, 0.3), ..MppiParams::default() };
    // Candidates: straight through the human, around the left, around the right, standing still.
    let mut cands = [[Vec2::zeros(); 60]; 4];
    for t in 0..60 {
        let side = if t < 10 {
            1.5
        } else if t >= 50 {
            -1.5
        } else {
            0.0
        };
        cands[0][t] = Vec2::new(1.0, 0.0);
        cands[1][t] = Vec2::new(1.0, side);
        cands[2][t] = Vec2::new(1.0, -side);
    }
    let mut ms = ModeSelectiveMppi::<60, 2>::new();
    let choice = ms
        .refine(&robot, &s, &cost, &params, &mut Gaussian::new(5), Vec2::zeros(), &[], cands.as_flattened(), 60, 60, 10)
        .unwrap();
    assert_eq!(ms.modes(), 2, "at most KS modes, whatever is asked");
    let chosen: Vec<usize> = ms.mode_costs().map(|(i, _)| i).collect();
    assert!(chosen.contains(&1) && chosen.contains(&2), "refined {chosen:?}, expected the two detours");
    let best = ms.mode_costs().map(|(_, c)| c).fold(f32::INFINITY, f32::min);
    assert_eq!(choice.cost, best);
    assert!(choice.candidate == 1 || choice.candidate == 2);
}

#[test]
fn planner_is_deterministic_and_survives_bad_input() {
    let robot = Robot::Unicycle(Default::default());
    let mut cfg = MppiPlannerConfig::reference(RobotKind::Unicycle);
    cfg.mppi.samples = 100;
    cfg.horizon = HorizonMode::Receding;
    let hs = [Human::new(Vec2::new(2.0, 1.0), Vec2::new(-0.5, 0.0))];
    let run = |normals, seed| {
        let mut p = MppiPlanner::<8, 40>::new(robot, MppiPlannerConfig { normals, ..cfg }, seed);
        let mut out = Vec::new();
        let mut s = RobotState::AT_REST_ORIGIN;
        for t in 0..10 {
            let goal = Vec2::new(5.0, 5.0);
            if t == 4 {
                let bad = RobotState { pos: Vec2::new(f32::NAN, 0.0), ..s };
                assert!(p.plan(&Observation { robot: bad, goal, humans: &hs }).is_err());
                continue;
            }
            let plan = p.plan(&Observation { robot: s, goal, humans: &hs }).unwrap();
            out.push(plan.control.x.to_bits());
            out.push(plan.control.y.to_bits());
            s = robot.step(&s, plan.control);
        }
        out
    };
    let (polar, zig) = (NormalMethod::Polar, NormalMethod::Ziggurat);
    assert_eq!(run(polar, 1), run(polar, 1));
    assert_ne!(run(polar, 1), run(polar, 2));
    // The ziggurat's perturbations: deterministic, and not the polar method's.
    assert_eq!(run(zig, 1), run(zig, 1));
    assert_ne!(run(zig, 1)[..2], run(polar, 1)[..2], "the method must reach the perturbations");
}
