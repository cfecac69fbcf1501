//! Properties of the guidance rewards and the MPPI proximity cost on random scenes.
//!
//! Gradients are checked in `f64` against central finite differences. The rewards are only
//! piecewise smooth (`min(0, ·)` and the top-5 choice switch), so a coordinate whose finite
//! difference straddles a switch is detected (two step sizes disagree) and skipped; the test
//! fails if more than two coordinates plus one in 25 are skipped (at the point or at up to two
//! points moved by 1e-5 from it), or if any other coordinate disagrees. Skips come in
//! clusters: a point within a stencil of one switch makes every coordinate that moves the
//! switch straddle it. The skip bound only guards against a reward that is rough everywhere:
//! the skipped finite differences never see the analytic gradient.

use flowmppi_core::{
    Human, Observation, RobotState, Scene, Vec2,
    guidance::reward::{
        GuidanceParams, GuidanceScene, cbf_reward, cbf_reward_grad, cbf_reward_grad_lanes, goal_reward,
        goal_reward_grad,
    },
    math::lanes::LANES,
    refine::cost::proximity,
};
use nalgebra::Vector2;
use proptest::prelude::*;

const N: usize = 24;

fn human_strategy() -> impl Strategy<Value = Human> {
    // Mix of humans anywhere within 4 m, and humans near the safety radius 0.5 m.
    let near = (0.0f32..std::f32::consts::TAU, 0.0f32..0.7);
    let anywhere = (0.0f32..std::f32::consts::TAU, 0.0f32..4.0);
    (prop_oneof![near, anywhere], -1.5f32..1.5, -1.5f32..1.5)
        .prop_map(|((a, r), vx, vy)| Human::new(Vec2::new(r * a.cos(), r * a.sin()), Vec2::new(vx, vy)))
}

fn scene_strategy() -> impl Strategy<Value = (Scene<N>, usize, Vec2)> {
    (
        prop::collection::vec(human_strategy(), 0..N),
        -3.0f32..3.0,
        -3.0f32..3.0,
        -5.0f32..8.0,
        -5.0f32..8.0,
        0usize..10,
        -0.5f32..0.5,
        -0.5f32..0.5,
    )
        .prop_map(|(hs, rx, ry, gx, gy, lag, ox, oy)| {
            let robot = RobotState::at_rest(Vec2::new(rx, ry), 0.0);
            let shifted: Vec<Human> = hs.iter().map(|h| Human::new(h.pos + robot.pos, h.vel)).collect();
            let obs = Observation { robot, goal: Vec2::new(gx, gy), humans: &shifted };
            (Scene::from_observation(&obs).expect("finite scene"), lag, Vec2::new(ox, oy))
        })
}

fn seq_strategy() -> impl Strategy<Value = Vec<Vector2<f64>>> {
    // Scaled velocities: ±2 m/s becomes ±0.2.
    prop::collection::vec((-0.2f64..0.2, -0.2f64..0.2).prop_map(|(x, y)| Vector2::new(x, y)), 1..81)
}

/// Checks an analytic gradient against central differences; returns (max rel error, skipped).
fn check_gradient(f: &dyn Fn(&[Vector2<f64>]) -> f64, u: &[Vector2<f64>], g: &[Vector2<f64>]) -> (f64, usize) {
    let scale = g.iter().map(|v| v.norm()).fold(0.0f64, f64::max).max(1e-9);
    let mut worst = 0.0f64;
    let mut skipped = 0;
    let mut w = u.to_vec();
    for k in 0..u.len() {
        for c in 0..2 {
            let fd = |eps: f64, w: &mut Vec<Vector2<f64>>| {
                let x0 = w[k][c];
                w[k][c] = x0 + eps;
                let fp = f(w);
                w[k][c] = x0 - eps;
                let fm = f(w);
                w[k][c] = x0;
                (fp - fm) / (2.0 * eps)
            };
            let d1 = fd(1e-7, &mut w);
            let d2 = fd(2.5e-8, &mut w);
            if (d1 - d2).abs() > 1e-4 * scale {
                skipped += 1; // a switch of the piecewise definition lies within the stencil
                continue;
            }
            worst = worst.max((g[k][c] - d1).abs() / scale);
        }
    }
    (worst, skipped)
}

/// True when the f64 gradient at `u` changes by more than `tol` (relative to its largest entry)
/// under a relative perturbation of 1e-5 of the whole sequence: a switch of the piecewise
/// definition (a `min(0, ·)` kink or a top-5 swap) lies within reach of f32 rounding, which is
/// about 6e-8 relative, so an f32 gradient may legitimately sit on the other side of it. The
/// reward's value is continuous across most switches, so comparing values does not detect them.
fn near_a_switch(gs: &GuidanceScene<N>, u: &[Vector2<f64>], tol: f64) -> bool {
    let grad_at = |s: f64| {
        let w: Vec<Vector2<f64>> = u.iter().map(|v| v * s).collect();
        let mut g = vec![Vector2::zeros(); u.len()];
        cbf_reward_grad(gs, &w, &mut g).unwrap();
        g
    };
    let (lo, hi) = (grad_at(1.0 - 1e-5), grad_at(1.0 + 1e-5));
    let scale = lo.iter().chain(&hi).map(|v| v.norm()).fold(0.0f64, f64::max).max(1e-9);
    lo.iter().zip(&hi).any(|(a, b)| (a - b).amax() > tol * scale)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn cbf_gradient_matches_finite_differences((scene, lag, origin) in scene_strategy(), u in seq_strategy()) {
        let gs = GuidanceScene::new(&scene, &GuidanceParams::default(), origin, lag).unwrap();
        let mut g = vec![Vector2::zeros(); u.len()];
        let r = cbf_reward_grad(&gs, &u, &mut g).unwrap();
        prop_assert!(r <= 0.0);
        prop_assert_eq!(r, cbf_reward(&gs, &u).unwrap());
        // A point within a stencil (1e-7) of a switch makes every coordinate that moves the
        // switch straddle it (seen once in 10⁵ random cases: 15 of 28 skipped). Such a point
        // is checked, then moved by a relative 1e-5 (positions move by about 1e-6 m, ten
        // stencils) and checked again, up to three times; the skip bound holds at the last.
        let mut skipped = 0;
        for attempt in 0..3 {
            let w: Vec<Vector2<f64>> = u.iter().map(|v| v * (1.0 + 1e-5 * attempt as f64)).collect();
            cbf_reward_grad(&gs, &w, &mut g).unwrap();
            let (err, s) = check_gradient(&|w| cbf_reward(&gs, w).unwrap(), &w, &g);
            prop_assert!(err < 1e-3, "relative gradient error {} (attempt {})", err, attempt);
            skipped = s;
            if skipped <= 2 + 2 * u.len() / 25 {
                break;
            }
        }
        prop_assert!(skipped <= 2 + 2 * u.len() / 25, "skipped {} of {}", skipped, 2 * u.len());
    }

    #[test]
    fn goal_gradient_matches_finite_differences((scene, lag, origin) in scene_strategy(), u in seq_strategy()) {
        let gs = GuidanceScene::new(&scene, &GuidanceParams::default(), origin, lag).unwrap();
        let mut g = vec![Vector2::zeros(); u.len()];
        let r = goal_reward_grad(&gs, &u, &mut g).unwrap();
        prop_assert!(r <= 0.0);
        let (err, skipped) = check_gradient(&|w| goal_reward(&gs, w).unwrap(), &u, &g);
        prop_assert!(err < 1e-3, "relative gradient error {}", err);
        prop_assert_eq!(skipped, 0);
    }

    #[test]
    fn f32_gradient_agrees_with_f64((scene, lag, origin) in scene_strategy(), u in seq_strategy()) {
        // The planner runs in f32: its gradient must agree with the f64 one to a few f32 ulps
        // of the largest entry (the adjoint's suffix sums are formed by subtraction).
        let gs = GuidanceScene::new(&scene, &GuidanceParams::default(), origin, lag).unwrap();
        let u32s: Vec<Vector2<f32>> = u.iter().map(|v| Vector2::new(v.x as f32, v.y as f32)).collect();
        let u64s: Vec<Vector2<f64>> = u32s.iter().map(|v| Vector2::new(v.x as f64, v.y as f64)).collect();
        let mut g32 = vec![Vector2::zeros(); u.len()];
        let mut g64 = vec![Vector2::zeros(); u.len()];
        cbf_reward_grad(&gs, &u32s, &mut g32).unwrap();
        cbf_reward_grad(&gs, &u64s, &mut g64).unwrap();
        let scale = g64.iter().map(|v| v.norm()).fold(0.0f64, f64::max).max(1e-9);
        let err = g32.iter().zip(&g64).map(|(a, b)| ((a.x as f64 - b.x).abs()).max((a.y as f64 - b.y).abs())).fold(0.0, f64::max);
        // Skip the rare case where f32 rounding flips a switch: the values disagree, or the
        // f64 gradient itself jumps within f32 rounding of this point.
        let r32 = cbf_reward(&gs, &u32s).unwrap() as f64;
        let r64 = cbf_reward(&gs, &u64s).unwrap();
        if (r32 - r64).abs() <= 1e-4 * r64.abs().max(1e-6) && !near_a_switch(&gs, &u64s, 1e-4) {
            prop_assert!(err / scale < 1e-3, "f32 vs f64 relative error {}", err / scale);
        }
    }

    #[test]
    fn batched_cbf_gradient_matches_finite_differences((scene, lag, origin) in scene_strategy(), u in seq_strategy()) {
        // `cbf_reward_grad_lanes` is what the planner runs. Each lane gets its own scaling of
        // the sequence; its f32 gradient is checked against central differences of the f64
        // reward at the same (f32) point, with the same switch rule and a tolerance that
        // leaves room for f32 rounding (as `f32_gradient_agrees_with_f64`).
        let gs = GuidanceScene::new(&scene, &GuidanceParams::default(), origin, lag).unwrap();
        let len = u.len();
        let lanes: Vec<Vec<Vec2>> = (0..LANES)
            .map(|l| u.iter().map(|v| Vec2::new(v.x as f32, v.y as f32) * (1.0 - 0.07 * l as f32)).collect())
            .collect();
        let mut grads: Vec<Vec<Vec2>> = vec![vec![Vec2::zeros(); len]; LANES];
        let useqs: [&[Vec2]; LANES] = core::array::from_fn(|l| lanes[l].as_slice());
        let r = {
            let mut it = grads.iter_mut();
            let mut gs_mut: [&mut [Vec2]; LANES] = core::array::from_fn(|_| it.next().unwrap().as_mut_slice());
            cbf_reward_grad_lanes(&gs, &useqs, len, &mut gs_mut).unwrap()
        };
        for l in 0..LANES {
            // The batched kernel must agree with the scalar f32 gradient at the same point to
            // f32 rounding, switch or no switch (both make the same f32 decisions).
            let mut g32 = vec![Vec2::zeros(); len];
            let r32 = cbf_reward_grad(&gs, &lanes[l], &mut g32).unwrap();
            let scale32 = g32.iter().map(|v| v.norm()).fold(0.0f32, f32::max).max(1e-9);
            let lane_err = grads[l].iter().zip(&g32).map(|(a, b)| (a - b).amax()).fold(0.0f32, f32::max);
            prop_assert!(lane_err <= 1e-5 * scale32, "lane {}: batched vs scalar f32 error {}", l, lane_err / scale32);
            prop_assert!((r[l] - r32).abs() <= 1e-5 * r32.abs().max(1e-6), "lane {}: reward {} vs {}", l, r[l], r32);
            let u64s: Vec<Vector2<f64>> = lanes[l].iter().map(|v| Vector2::new(v.x as f64, v.y as f64)).collect();
            let r64 = cbf_reward(&gs, &u64s).unwrap();
            // Skip a lane where f32 rounding flips a switch: the values disagree, or the f64
            // gradient jumps within f32 rounding of this point.
            if (r[l] as f64 - r64).abs() > 1e-4 * r64.abs().max(1e-6) || near_a_switch(&gs, &u64s, 1e-4) {
                continue;
            }
            let g64: Vec<Vector2<f64>> = grads[l].iter().map(|v| Vector2::new(v.x as f64, v.y as f64)).collect();
            let (err, skipped) = check_gradient(&|w| cbf_reward(&gs, w).unwrap(), &u64s, &g64);
            prop_assert!(err < 2e-3, "lane {}: relative gradient error {} ({} of {} coordinates at a switch)", l, err, skipped, 2 * len);
            // No skip bound here: `cbf_gradient_matches_finite_differences` bounds the skips
            // of the same reward, and this lane's gradient equals the scalar one (above).
        }
    }

    #[test]
    fn cbf_is_zero_when_everyone_is_far_and_leaving(
        humans in prop::collection::vec((0.0f32..std::f32::consts::TAU, 8.0f32..20.0, 0.0f32..1.5), 0..N),
        u in prop::collection::vec((-0.1f64..0.1, -0.1f64..0.1).prop_map(|(x, y)| Vector2::new(x, y)), 1..21),
    ) {
        // Robot at ≤ 1 m/s for ≤ 2 s stays within 2 m; humans ≥ 8 m away walk radially away.
        let hs: Vec<Human> = humans.iter().map(|&(a, r, s)| {
            let dir = Vec2::new(a.cos(), a.sin());
            Human::new(dir * r, dir * s)
        }).collect();
        let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(6.0, 6.0), humans: &hs };
        let scene = Scene::<N>::from_observation(&obs).unwrap();
        let gs = GuidanceScene::new(&scene, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
        let mut g = vec![Vector2::zeros(); u.len()];
        prop_assert_eq!(cbf_reward_grad(&gs, &u, &mut g).unwrap(), 0.0);
        prop_assert!(g.iter().all(|v| *v == Vector2::zeros()));
    }

    #[test]
    fn proximity_never_increases_with_distance_and_saturates_inside_r(a in 0.0f32..5.0, b in 0.0f32..5.0) {
        let (near, far) = if a <= b { (a, b) } else { (b, a) };
        prop_assert!(proximity(far, 20.0, 0.5) <= proximity(near, 20.0, 0.5));
        if near <= 0.5 {
            prop_assert_eq!(proximity(near, 20.0, 0.5), 1.0);
        }
        prop_assert!((0.0..=1.0).contains(&proximity(a, 20.0, 0.5)));
    }
}

#[test]
fn a_switch_is_not_hidden_by_the_skip_rule() {
    // Guard for the test itself: a wrong gradient (sign flipped) must be caught.
    let hs = [Human::new(Vec2::new(0.3, 0.0), Vec2::new(-0.5, 0.0))];
    let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(6.0, 6.0), humans: &hs };
    let scene = Scene::<N>::from_observation(&obs).unwrap();
    let gs = GuidanceScene::new(&scene, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
    let u = vec![Vector2::new(0.1, 0.02); 20];
    let mut g = vec![Vector2::zeros(); u.len()];
    cbf_reward_grad(&gs, &u, &mut g).unwrap();
    let wrong: Vec<_> = g.iter().map(|v| -v).collect();
    let (err, _) = check_gradient(&|w| cbf_reward(&gs, w).unwrap(), &u, &wrong);
    assert!(err > 0.1, "a flipped gradient went unnoticed ({err})");
    let (err, skipped) = check_gradient(&|w| cbf_reward(&gs, w).unwrap(), &u, &g);
    assert!(err < 1e-3 && skipped == 0, "{err} {skipped}");
}

/// A fixed sweep of 300 random scenes (the core's own seeded generator), printing the largest
/// relative gradient errors so that the figure can be quoted; fails above 1e-3.
#[test]
fn gradient_error_sweep() {
    use flowmppi_core::rng::Xoshiro128pp;
    let mut r = Xoshiro128pp::from_u64(2024);
    let (mut worst_cbf, mut worst_goal, mut skipped, mut coords) = (0.0f64, 0.0f64, 0usize, 0usize);
    for _ in 0..300 {
        let n = (r.next_word() % 20) as usize;
        let hs: Vec<Human> = (0..n)
            .map(|_| {
                let (a, d) = (
                    r.uniform(0.0, std::f32::consts::TAU),
                    if r.next_word().is_multiple_of(2) { r.uniform(0.0, 0.7) } else { r.uniform(0.0, 4.0) },
                );
                Human::new(Vec2::new(d * a.cos(), d * a.sin()), Vec2::new(r.uniform(-1.5, 1.5), r.uniform(-1.5, 1.5)))
            })
            .collect();
        let obs = Observation {
            robot: RobotState::AT_REST_ORIGIN,
            goal: Vec2::new(r.uniform(-5.0, 8.0), r.uniform(-5.0, 8.0)),
            humans: &hs,
        };
        let scene = Scene::<N>::from_observation(&obs).unwrap();
        let gs = GuidanceScene::new(&scene, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
        let len = 1 + (r.next_word() % 80) as usize;
        let u: Vec<Vector2<f64>> =
            (0..len).map(|_| Vector2::new(r.uniform(-0.2, 0.2) as f64, r.uniform(-0.2, 0.2) as f64)).collect();
        let mut g = vec![Vector2::zeros(); len];
        cbf_reward_grad(&gs, &u, &mut g).unwrap();
        let (e, s) = check_gradient(&|w| cbf_reward(&gs, w).unwrap(), &u, &g);
        worst_cbf = worst_cbf.max(e);
        skipped += s;
        coords += 2 * len;
        goal_reward_grad(&gs, &u, &mut g).unwrap();
        let (e, _) = check_gradient(&|w| goal_reward(&gs, w).unwrap(), &u, &g);
        worst_goal = worst_goal.max(e);
    }
    println!(
        "gradient sweep: max relative error cbf {worst_cbf:.2e} goal {worst_goal:.2e}; {skipped} of {coords} coordinates at a switch"
    );
    assert!(worst_cbf < 1e-3 && worst_goal < 1e-3);
}
