//! Reward-guided sampling: unguided limit, safety weight, warm start, two modes.

#![allow(clippy::needless_range_loop)] // index loops mirror the maths here

use flowmppi_core::{
    DT, Human, Observation, RobotState, Scene, Vec2,
    guidance::reward::{GuidanceParams, GuidanceScene},
    guidance::sampler::{DdimConfig, Generator, GuidedSampler, RewardOn, SamplerConfig, Start},
    prior::{DiffusionSchedule, VelocityField},
    rng::Gaussian,
};
use flowmppi_tests::{GaussianDiffusion, GaussianEndpointField, GaussianField};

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

#[test]
fn flow_guidance_on_the_noisy_sequence_or_late_still_keeps_away_from_a_human() {
    let h = Human::new(Vec2::new(2.0, 0.1), Vec2::zeros());
    let sc = scene(&[h]);
    let gs = GuidanceScene::new(&sc, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let mut s = Box::new(GuidedSampler::<S, L>::new());
    let mut off = SamplerConfig::default();
    off.w_safe.iter_mut().for_each(|w| *w = 0.0);
    s.sample(&field(), &gs, &off, &[], L, Start::Cold, &mut Gaussian::new(9), &mut []).unwrap();
    let unguided = min_clearance(&s, &h);
    let mut ends = Vec::new();
    for (reward, late) in [
        (RewardOn::Predicted, None),
        (RewardOn::Noisy, None),
        (RewardOn::Predicted, Some(3)),
        (RewardOn::Noisy, Some(3)),
    ] {
        let mut on = SamplerConfig { flow_reward: reward, flow_guided_steps: late, ..SamplerConfig::default() };
        on.w_safe.iter_mut().for_each(|w| *w = 2.0);
        s.sample(&field(), &gs, &on, &[], L, Start::Cold, &mut Gaussian::new(9), &mut []).unwrap();
        let guided = min_clearance(&s, &h);
        assert!(guided > unguided + 0.03, "{reward:?}, last {late:?}: clearance {guided} against {unguided} unguided");
        assert_eq!(s.guided_steps(), late.unwrap_or(9), "{reward:?}, last {late:?}");
        ends.push(s.sequence(0).unwrap().to_vec());
    }
    // Each option changes the samples.
    for i in 0..ends.len() {
        for j in i + 1..ends.len() {
            assert_ne!(ends[i], ends[j], "options {i} and {j} gave the same samples");
        }
    }
}

#[test]
fn flow_guided_steps_bound_where_guidance_acts() {
    let h = Human::new(Vec2::new(2.0, 0.1), Vec2::zeros());
    let sc = scene(&[h]);
    let gs = GuidanceScene::new(&sc, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let run = |cfg: &SamplerConfig| {
        let mut s = Box::new(GuidedSampler::<S, L>::new());
        s.sample(&field(), &gs, cfg, &[], L, Start::Cold, &mut Gaussian::new(5), &mut []).unwrap();
        (0..S).map(|b| s.sequence(b).unwrap().to_vec()).collect::<Vec<_>>()
    };
    let mut off = SamplerConfig::default();
    off.w_safe.iter_mut().for_each(|w| *w = 0.0);
    off.goal_weight = 0.0;
    // No guided step is the plain flow, bit for bit; as many guided steps as the schedule
    // has (or more) is the reference.
    assert_eq!(run(&SamplerConfig { flow_guided_steps: Some(0), ..SamplerConfig::default() }), run(&off));
    let all = run(&SamplerConfig::default());
    assert_eq!(run(&SamplerConfig { flow_guided_steps: Some(9), ..SamplerConfig::default() }), all);
    assert_eq!(run(&SamplerConfig { flow_guided_steps: Some(50), ..SamplerConfig::default() }), all);
    assert_ne!(run(&SamplerConfig { flow_guided_steps: Some(8), ..SamplerConfig::default() }), all);
}

#[test]
fn a_budget_cut_before_the_guided_steps_still_guides() {
    use flowmppi_core::budget::WorkBudget;
    let h = Human::new(Vec2::new(2.0, 0.1), Vec2::zeros());
    let sc = scene(&[h]);
    let gs = GuidanceScene::new(&sc, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let mut s = Box::new(GuidedSampler::<S, L>::new());
    // Guidance only in the last 3 of 9 cold steps, and a budget of two steps: the second
    // step, unguided by the schedule, jumps to τ = 1 and must be guided.
    let late = SamplerConfig { flow_guided_steps: Some(3), ..SamplerConfig::default() };
    let mut off = late.clone();
    off.w_safe.iter_mut().for_each(|w| *w = 0.0);
    off.goal_weight = 0.0;
    let mut clear = [0.0f32; 2];
    for (c, cfg) in clear.iter_mut().zip([&off, &late]) {
        let mut budget = WorkBudget::new(2 * S as u32, u32::MAX);
        s.sample_within(&field(), &gs, cfg, &[], L, Start::Cold, &mut Gaussian::new(3), &mut [], &mut budget).unwrap();
        assert!(s.was_cut() && s.flow_steps() == 2);
        *c = min_clearance(&s, &h);
    }
    assert_eq!(s.guided_steps(), 1);
    assert!(clear[1] > clear[0] + 0.05, "cut and guided: clearance {} against {} unguided", clear[1], clear[0]);
}

fn diffusion(spread: f32) -> GaussianDiffusion {
    GaussianDiffusion { mean: Vec2::new(0.1, 0.0), spread, max_len: 80, schedule: DiffusionSchedule::REFERENCE }
}

fn ddim_config(steps: usize, guided_steps: usize, reward_on: RewardOn) -> SamplerConfig {
    SamplerConfig { generator: Generator::Ddim(DdimConfig { steps, guided_steps, reward_on }), ..Default::default() }
}

#[test]
fn ddim_of_an_exact_x0_model_samples_its_data_distribution() {
    // No guidance. With the exact posterior mean of Gaussian data, DDIM (η = 0) follows the
    // probability-flow ODE: with 1000 steps the samples have the data's mean and spread (a
    // wrong ε̂ or mixing coefficient would not). With 50 steps the spread shrinks (0.017
    // for 0.03, DDIM's known under-dispersion at few steps); there the sampler must equal
    // the textbook recurrence run here on the same noise.
    let sc = scene(&[]);
    let gs = GuidanceScene::new(&sc, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let unguided = |steps| {
        let mut cfg = ddim_config(steps, 10, RewardOn::Noisy);
        cfg.w_safe.iter_mut().for_each(|w| *w = 0.0);
        cfg.goal_weight = 0.0;
        cfg
    };
    let mut s = Box::new(GuidedSampler::<S, L>::new());
    s.sample(&diffusion(0.03), &gs, &unguided(1000), &[], L, Start::Cold, &mut Gaussian::new(4), &mut []).unwrap();
    assert_eq!((s.flow_steps(), s.guided_steps()), (1000, 10));
    let xs: Vec<f32> = (0..S).flat_map(|b| s.sequence(b).unwrap().iter().map(|u| u.x).collect::<Vec<_>>()).collect();
    let n = xs.len() as f32;
    let mean = xs.iter().sum::<f32>() / n;
    let sd = (xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f32>() / n).sqrt();
    assert!((mean - 0.1).abs() < 0.003, "mean {mean}");
    assert!((sd - 0.03).abs() < 0.003, "spread {sd}");

    let m = diffusion(0.03);
    s.sample(&m, &gs, &unguided(50), &[], L, Start::Cold, &mut Gaussian::new(4), &mut []).unwrap();
    let mut rng = Gaussian::new(4);
    let d = DiffusionSchedule::REFERENCE;
    let mut v = vec![Vec2::zeros(); L];
    for b in 0..S {
        let mut x: Vec<Vec2> = (0..L).map(|_| Vec2::new(rng.standard(), rng.standard())).collect();
        for i in 0..50 {
            let (t, t1) = (d.ddim_level(i, 50), d.ddim_level(i + 1, 50));
            let (a, a1) = (d.alpha_bar(t), d.alpha_bar(t1));
            m.eval_batch(&x, L, Vec2::zeros(), d.flow_time(t), &mut v, &mut []).unwrap();
            for (xt, x0) in x.iter_mut().zip(&v) {
                let eps = (*xt - x0 * a.sqrt()) / (1.0 - a).sqrt();
                *xt = x0 * a1.sqrt() + eps * (1.0 - a1).sqrt();
            }
        }
        let got = s.sequence(b).unwrap();
        for (g, want) in got.iter().zip(&x) {
            assert!((g - want).norm() < 1e-5, "sample {b}: {g:?} against {want:?}");
        }
    }

    // A point mass is reproduced exactly, history inpainted.
    let hist = [Vec2::new(0.05, 0.01), Vec2::new(0.06, 0.0)];
    s.sample(&diffusion(0.0), &gs, &unguided(50), &hist, L, Start::Cold, &mut Gaussian::new(4), &mut []).unwrap();
    for b in 0..S {
        let q = s.sequence(b).unwrap();
        assert_eq!(&q[..2], &hist[..]);
        assert!(q[2..].iter().all(|u| (u - Vec2::new(0.1, 0.0)).norm() < 1e-6), "sample {b}");
    }
}

#[test]
fn ddim_guidance_keeps_samples_away_from_a_human_on_either_reward() {
    let h = Human::new(Vec2::new(2.0, 0.0), Vec2::zeros());
    let sc = scene(&[h]);
    let gs = GuidanceScene::new(&sc, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let mut s = Box::new(GuidedSampler::<S, L>::new());
    let mut off = ddim_config(50, 10, RewardOn::Noisy);
    off.w_safe.iter_mut().for_each(|w| *w = 0.0);
    s.sample(&diffusion(0.03), &gs, &off, &[], L, Start::Cold, &mut Gaussian::new(9), &mut []).unwrap();
    let unguided = min_clearance(&s, &h);
    for reward in [RewardOn::Noisy, RewardOn::Predicted] {
        let mut on = ddim_config(50, 10, reward);
        on.w_safe.iter_mut().for_each(|w| *w = 2.0);
        s.sample(&diffusion(0.03), &gs, &on, &[], L, Start::Cold, &mut Gaussian::new(9), &mut []).unwrap();
        let guided = min_clearance(&s, &h);
        assert!(guided > unguided + 0.05, "{reward:?}: clearance {guided} against {unguided} unguided");
    }
}

#[test]
fn ddim_refuses_a_flow_field_a_warm_start_and_bad_step_counts() {
    use flowmppi_core::{BlobError, ConfigError, Error};
    let sc = scene(&[]);
    let gs = GuidanceScene::new(&sc, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let mut s = Box::new(GuidedSampler::<S, L>::new());
    let ddim = ddim_config(50, 10, RewardOn::Noisy);
    let mut g = Gaussian::new(1);
    // A flow field under DDIM, and a diffusion model under the flow generator.
    let r = s.sample(&field(), &gs, &ddim, &[], L, Start::Cold, &mut g, &mut []);
    assert_eq!(r, Err(Error::InvalidModel(BlobError::Objective)));
    let r = s.sample(&diffusion(0.03), &gs, &SamplerConfig::default(), &[], L, Start::Cold, &mut g, &mut []);
    assert_eq!(r, Err(Error::InvalidModel(BlobError::Objective)));
    let prev = [Vec2::new(0.1, 0.0); L];
    let r = s.sample(&diffusion(0.03), &gs, &ddim, &[], L, Start::Warm(&prev), &mut g, &mut []);
    assert_eq!(r, Err(Error::InvalidConfig(ConfigError::DdimWarmStart)));
    for (steps, guided) in [(0, 0), (10, 11), (1001, 10)] {
        assert_eq!(ddim_config(steps, guided, RewardOn::Noisy).validate(), Err(ConfigError::DdimSteps));
    }
    // After the errors the sampler still samples.
    s.sample(&diffusion(0.03), &gs, &ddim, &[], L, Start::Cold, &mut g, &mut []).unwrap();
}

#[test]
fn an_end_point_field_samples_the_same_flow_as_its_velocity_field() {
    // Guided, warm and cold: the end-point model's output turned into a velocity must give
    // the velocity model's samples (up to rounding), so both parameterizations plan alike.
    let h = Human::new(Vec2::new(2.0, 0.3), Vec2::new(-0.5, 0.0));
    let sc = scene(&[h]);
    let gs = GuidanceScene::new(&sc, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let cfg = SamplerConfig::default();
    let (mut a, mut b) = (Box::new(GuidedSampler::<S, L>::new()), Box::new(GuidedSampler::<S, L>::new()));
    let prev = [Vec2::new(0.09, 0.01); L];
    for start in [Start::Cold, Start::Warm(&prev)] {
        a.sample(&field(), &gs, &cfg, &[], L, start, &mut Gaussian::new(3), &mut []).unwrap();
        b.sample(&GaussianEndpointField(field()), &gs, &cfg, &[], L, start, &mut Gaussian::new(3), &mut []).unwrap();
        for i in 0..S {
            for (x, y) in a.sequence(i).unwrap().iter().zip(b.sequence(i).unwrap()) {
                assert!((x - y).norm() < 1e-4, "sample {i}: {x:?} against {y:?}");
            }
        }
    }
    // Under DDIM it is refused: it is not a diffusion model.
    let r = b.sample(
        &GaussianEndpointField(field()),
        &gs,
        &ddim_config(50, 10, RewardOn::Noisy),
        &[],
        L,
        Start::Cold,
        &mut Gaussian::new(3),
        &mut [],
    );
    assert_eq!(r, Err(flowmppi_core::Error::InvalidModel(flowmppi_core::BlobError::Objective)));
}
