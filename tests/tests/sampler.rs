//! Reward-guided sampling: unguided limit, safety weight, warm start, two modes.

#![allow(clippy::needless_range_loop)] // index loops mirror the maths here

use flowmppi_core::{
    DT, Human, Observation, RobotState, Scene, Vec2,
    guidance::reward::{GuidanceParams, GuidanceScene},
    guidance::sampler::{GuidedSampler, SamplerConfig, Start},
    prior::VelocityField,
    rng::Gaussian,
};
use flowmppi_tests::GaussianField;

const S: usize = 100;
const L: usize = 40;

fn field() -> GaussianField {
    // 1 m/s along +x (0.1 in scaled units), spread 0.3 m/s per step.
    GaussianField { mean: Vec2::new(0.1, 0.0), spread: 0.03, max_len: 80 }
}

fn scene(humans: &[Human]) -> Scene<8> {
    Scene::from_observation(&Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(4.0, 0.0), humans })
        .unwrap()
}

fn positions(seq: &[Vec2]) -> Vec<Vec2> {
    // Metres, world frame (axis 0): scaled velocity × 10 × dt, summed.
    let mut p = Vec2::zeros();
    seq.iter()
        .map(|u| {
            p += u * (10.0 * DT);
            p
        })
        .collect()
}

fn min_clearance(s: &GuidedSampler<S, L>, human: &Human) -> f32 {
    (0..S)
        .map(|b| {
            positions(s.sequence(b).unwrap())
                .iter()
                .enumerate()
                .map(|(t, p)| (p - human.predict(t + 1)).norm())
                .fold(f32::INFINITY, f32::min)
        })
        .fold(f32::INFINITY, f32::min)
}

#[test]
fn without_guidance_the_sampler_is_the_plain_flow() {
    let hs = [Human::new(Vec2::new(2.0, 0.0), Vec2::zeros())];
    let sc = scene(&hs);
    let gs = GuidanceScene::new(&sc, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let mut cfg = SamplerConfig::default();
    cfg.w_safe.iter_mut().for_each(|w| *w = 0.0);
    cfg.goal_weight = 0.0;
    let mut s = Box::new(GuidedSampler::<S, L>::new());
    s.sample(&field(), &gs, &cfg, &[], L, Start::Cold, &mut Gaussian::new(4), &mut []).unwrap();

    // Reference: Euler over the cold schedule with the same noise, no guidance.
    let mut rng = Gaussian::new(4);
    let mut z: Vec<Vec<Vec2>> =
        (0..S).map(|_| (0..L).map(|_| Vec2::new(rng.standard(), rng.standard())).collect()).collect();
    let sched = &cfg.cold_schedule;
    let mut v = vec![Vec2::zeros(); L];
    for i in 0..sched.len() - 1 {
        for row in z.iter_mut() {
            field().eval_batch(row, L, Vec2::zeros(), sched[i], &mut v, &mut []).unwrap();
            for (x, vt) in row.iter_mut().zip(&v) {
                *x += vt * (sched[i + 1] - sched[i]);
            }
        }
    }
    for b in 0..S {
        assert_eq!(s.sequence(b).unwrap(), &z[b][..], "sample {b}");
    }
}

#[test]
fn a_larger_safety_weight_keeps_farther_from_the_human() {
    let hs = [Human::new(Vec2::new(2.0, 0.1), Vec2::zeros())];
    let sc = scene(&hs);
    let gs = GuidanceScene::new(&sc, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let mut prev = -1.0;
    for w in [0.0f32, 0.5, 2.0] {
        let mut cfg = SamplerConfig::default();
        cfg.w_safe.iter_mut().for_each(|x| *x = w);
        let mut s = Box::new(GuidedSampler::<S, L>::new());
        s.sample(&field(), &gs, &cfg, &[], L, Start::Cold, &mut Gaussian::new(9), &mut []).unwrap();
        let c = min_clearance(&s, &hs[0]);
        assert!(c > prev, "w_safe {w}: smallest clearance {c} m, not above {prev} m");
        prev = c;
    }
}

#[test]
fn a_warm_start_near_one_returns_the_previous_solution() {
    let sc = scene(&[]);
    let gs = GuidanceScene::new(&sc, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let prev: Vec<Vec2> = (0..L).map(|t| Vec2::new(0.1, 0.05 * (t as f32 * 0.2).sin())).collect();
    for (t0, tol) in [(0.999f32, 5e-3f32), (0.99999, 5e-5)] {
        let mut cfg = SamplerConfig::default();
        cfg.warm_schedule.clear();
        cfg.warm_schedule.extend_from_slice(&[t0, 1.0]).unwrap();
        let mut s = Box::new(GuidedSampler::<S, L>::new());
        s.sample(&field(), &gs, &cfg, &[], L, Start::Warm(&prev), &mut Gaussian::new(2), &mut []).unwrap();
        let err = (0..S)
            .flat_map(|b| s.sequence(b).unwrap().iter().zip(&prev).map(|(a, p)| (a - p).norm()).collect::<Vec<_>>())
            .fold(0.0, f32::max);
        assert!(err < tol, "τ0 = {t0}: deviates by {err}");
    }
}

#[test]
fn one_human_ahead_splits_the_samples_left_and_right() {
    let human = Human::new(Vec2::new(2.0, 0.0), Vec2::zeros());
    let sc = scene(&[human]);
    let gs = GuidanceScene::new(&sc, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let mut cfg = SamplerConfig::default();
    cfg.w_safe.iter_mut().for_each(|x| *x = 1.0);
    let mut s = Box::new(GuidedSampler::<S, L>::new());
    s.sample(&field(), &gs, &cfg, &[], L, Start::Cold, &mut Gaussian::new(13), &mut []).unwrap();
    let (mut left, mut right) = (0, 0);
    for b in 0..S {
        let ps = positions(s.sequence(b).unwrap());
        // Lateral offset where the sample passes the human's x.
        let Some(p) = ps.iter().find(|p| p.x >= human.pos.x) else { continue };
        let clear = ps.iter().map(|q| (q - human.pos).norm()).fold(f32::INFINITY, f32::min);
        if clear > 0.5 {
            if p.y > 0.0 { left += 1 } else { right += 1 }
        }
    }
    assert!(left >= S / 5 && right >= S / 5, "left {left}, right {right} of {S}");
}

#[test]
fn bad_arguments_are_errors() {
    let sc = scene(&[]);
    let gs = GuidanceScene::new(&sc, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let cfg = SamplerConfig::default();
    let mut s = Box::new(GuidedSampler::<S, L>::new());
    let mut rng = Gaussian::new(1);
    let f = field();
    assert!(s.sample(&f, &gs, &cfg, &[], L + 1, Start::Cold, &mut rng, &mut []).is_err());
    assert!(s.sample(&f, &gs, &cfg, &[], 0, Start::Cold, &mut rng, &mut []).is_err());
    let hist = [Vec2::new(f32::NAN, 0.0)];
    assert!(s.sample(&f, &gs, &cfg, &hist, 10, Start::Cold, &mut rng, &mut []).is_err());
    let short = [Vec2::zeros(); 5];
    assert!(s.sample(&f, &gs, &cfg, &[], 10, Start::Warm(&short), &mut rng, &mut []).is_err());
    let mut bad = cfg.clone();
    bad.cold_schedule.clear();
    assert!(s.sample(&f, &gs, &bad, &[], 10, Start::Cold, &mut rng, &mut []).is_err());
    // A field that returns NaN is caught.
    let nan = GaussianField { mean: Vec2::new(f32::NAN, 0.0), ..f };
    assert!(s.sample(&nan, &gs, &cfg, &[], 10, Start::Cold, &mut rng, &mut []).is_err());
}
