//! Robot models: tracking of single-integrator velocity sequences, settling, limits.

#![allow(clippy::needless_range_loop)] // index loops mirror the maths here

use flowmppi_core::{ControlLimits, DT, DoubleIntegrator, RobotModel, RobotState, SingleIntegrator, Unicycle, Vec2};
use proptest::prelude::*;

/// Integrates the desired velocities from the tracked point's start: where it should be.
fn ideal_path(start: Vec2, vel: &[Vec2]) -> Vec<Vec2> {
    let mut p = start;
    vel.iter()
        .map(|v| {
            p += v * DT;
            p
        })
        .collect()
}

fn tracked_path<M: RobotModel>(m: &M, start: &RobotState, vel: &[Vec2]) -> Vec<Vec2> {
    let mut controls = vec![Vec2::zeros(); vel.len()];
    m.track(start, vel, &mut controls).unwrap();
    let mut s = *start;
    controls
        .iter()
        .map(|u| {
            s = m.step(&s, *u);
            m.tracked_point(&s)
        })
        .collect()
}

#[test]
fn unicycle_control_point_follows_a_straight_line_exactly() {
    let m = Unicycle::default();
    let vel = vec![Vec2::new(1.2, 0.0); 80];
    let start = RobotState::AT_REST_ORIGIN;
    let got = tracked_path(&m, &start, &vel);
    let want = ideal_path(m.tracked_point(&start), &vel);
    let err = got.iter().zip(&want).map(|(a, b)| (a - b).norm()).fold(0.0, f32::max);
    assert!(err < 1e-4, "straight-line error {err} m");
}

#[test]
fn unicycle_control_point_follows_a_turn() {
    // 1 m/s along a heading that turns at 0.5 rad/s (ω stays well inside ±2 rad/s).
    // Tolerance: Euler adds ≈ d·ω²·dt²/2 = 1.25e-4 m per step; over 80 steps ≤ 1 cm plus the
    // unmodelled lag, so we require ≤ 2 cm everywhere.
    let m = Unicycle::default();
    let vel: Vec<Vec2> = (0..80)
        .map(|t| {
            let a = 0.5 * t as f32 * DT;
            Vec2::new(a.cos(), a.sin())
        })
        .collect();
    let start = RobotState::AT_REST_ORIGIN;
    let got = tracked_path(&m, &start, &vel);
    let want = ideal_path(m.tracked_point(&start), &vel);
    let err = got.iter().zip(&want).map(|(a, b)| (a - b).norm()).fold(0.0, f32::max);
    assert!(err < 0.02, "turning error {err} m");
    // And it really turned: the end point is far from the straight-line end.
    assert!((got[79] - Vec2::new(8.1, 0.0)).norm() > 2.0);
}

#[test]
fn double_integrator_settles_on_a_constant_velocity() {
    let m = DoubleIntegrator::default();
    let target = Vec2::new(1.0, -0.5);
    let vel = vec![target; 80];
    let mut controls = vec![Vec2::zeros(); 80];
    let end = m.track(&RobotState::AT_REST_ORIGIN, &vel, &mut controls).unwrap();
    assert!((end.vel - target).norm() < 1e-4, "velocity error {}", (end.vel - target).norm());
    // Feedback gain 3 at dt 0.1: the error shrinks by 0.7 per step once out of saturation.
    let mut s = RobotState::AT_REST_ORIGIN;
    for (t, u) in controls.iter().enumerate() {
        s = m.step(&s, *u);
        if t == 30 {
            assert!((s.vel - target).norm() < 1e-3);
        }
    }
}

#[test]
fn double_integrator_tracks_a_velocity_ramp_with_feed_forward() {
    let m = DoubleIntegrator::default();
    let vel: Vec<Vec2> = (0..40).map(|t| Vec2::new(0.02 * t as f32, 0.0)).collect();
    let mut controls = vec![Vec2::zeros(); 40];
    m.track(&RobotState::AT_REST_ORIGIN, &vel, &mut controls).unwrap();
    let mut s = RobotState::AT_REST_ORIGIN;
    for (t, u) in controls.iter().enumerate() {
        s = m.step(&s, *u);
        if t + 1 < 40 {
            // After step t the velocity matches the desired u_{t+1} exactly (ramp, no error).
            assert!((s.vel - vel[t + 1]).norm() < 1e-5, "t {t}: {} vs {}", s.vel, vel[t + 1]);
        }
    }
}

#[test]
fn single_integrator_moves_by_u_dt() {
    let m = SingleIntegrator::default();
    let s = m.step(&RobotState::AT_REST_ORIGIN, Vec2::new(1.0, 2.0));
    assert!((s.pos - Vec2::new(0.1, 0.2)).norm() < 1e-7);
    let s = m.step(&s, Vec2::new(10.0, -10.0));
    assert!((s.vel - Vec2::new(2.0, -2.0)).norm() == 0.0, "limits apply");
}

#[test]
fn tracking_rejects_bad_arguments() {
    let m = Unicycle::default();
    let vel = [Vec2::new(1.0, 0.0); 4];
    let mut short = [Vec2::zeros(); 3];
    assert!(m.track(&RobotState::AT_REST_ORIGIN, &vel, &mut short).is_err());
    let mut ok = [Vec2::zeros(); 4];
    let bad = RobotState::at_rest(Vec2::new(f32::NAN, 0.0), 0.0);
    assert!(m.track(&bad, &vel, &mut ok).is_err());
}

fn any_control() -> impl Strategy<Value = Vec2> {
    let v = prop_oneof![-1e6f32..1e6, Just(f32::NAN), Just(f32::INFINITY), Just(f32::NEG_INFINITY), -3.0f32..3.0];
    (v.clone(), v).prop_map(|(a, b)| Vec2::new(a, b))
}

proptest! {
    #[test]
    fn limits_hold_and_state_stays_finite(us in prop::collection::vec(any_control(), 1..40), a in 0.5f32..3.0) {
        let lim = ControlLimits::symmetric(a);
        let uni = Unicycle { limits: lim, ..Unicycle::default() };
        let di = DoubleIntegrator { limits: lim, ..DoubleIntegrator::default() };
        let si = SingleIntegrator { limits: lim };
        let mut c = vec![Vec2::zeros(); us.len()];
        for (k, m) in [&uni as &dyn RobotModel, &di, &si].into_iter().enumerate() {
            m.track(&RobotState::AT_REST_ORIGIN, &us, &mut c).unwrap();
            prop_assert!(c.iter().all(|u| lim.contains(*u)), "tracked controls outside limits");
            let mut s = RobotState::AT_REST_ORIGIN;
            for u in &us {
                let before = s;
                s = m.step(&s, *u);
                prop_assert!(s.is_finite());
                let tol = 1e-4 * (1.0 + before.vel.norm());
                match k {
                    // Unicycle: speed ≤ a, turn ≤ a·dt per step.
                    0 => {
                        prop_assert!((s.pos - before.pos).norm() <= a * DT + tol);
                        let turn = flowmppi_core::robot::wrap_angle(s.heading - before.heading).abs();
                        prop_assert!(turn <= a * DT + 1e-5);
                    }
                    // Double integrator: |Δv| ≤ √2·a·dt.
                    1 => prop_assert!((s.vel - before.vel).norm() <= std::f32::consts::SQRT_2 * a * DT + tol),
                    // Single integrator: the velocity itself is within the box.
                    _ => prop_assert!(lim.contains(s.vel)),
                }
            }
        }
    }
}

/// `brake` is the fallback control on a planner error: every model ends the step as close to
/// rest as its limits allow, and a non-finite state gives zero.
#[test]
fn brake_brings_each_model_closest_to_rest() {
    let s = RobotState { pos: Vec2::new(1.0, 2.0), heading: 0.3, vel: Vec2::new(1.5, -0.8) };
    for m in [flowmppi_core::RobotKind::Unicycle, flowmppi_core::RobotKind::SingleIntegrator] {
        let robot = m.model();
        assert_eq!(robot.brake(&s), Vec2::zeros(), "{m:?}");
        assert_eq!(robot.step(&s, robot.brake(&s)).vel, Vec2::zeros(), "{m:?} stops at once");
    }
    let di = flowmppi_core::RobotKind::DoubleIntegrator.model();
    let slow = RobotState { vel: Vec2::new(0.05, -0.02), ..s };
    assert_eq!(di.step(&slow, di.brake(&slow)).vel, Vec2::zeros(), "a slow robot stops in one step");
    // A fast one decelerates at the limit, never past rest.
    let mut x = s;
    for _ in 0..200 {
        let a = di.brake(&x);
        assert!(di.limits().contains(a));
        let next = di.step(&x, a);
        assert!(next.vel.norm() <= x.vel.norm() + 1e-6);
        assert!(next.vel.x * s.vel.x >= 0.0 && next.vel.y * s.vel.y >= 0.0, "never reverses");
        x = next;
    }
    assert!(x.vel.norm() < 1e-6, "at rest after braking: {:?}", x.vel);
    let bad = RobotState { vel: Vec2::new(f32::NAN, f32::INFINITY), ..s };
    assert!(di.brake(&bad).iter().all(|c| c.is_finite()));
}

/// The double integrator's speed limit: with the reference's `max_speed = ∞` a step is
/// exactly `v += a·dt`; with a limit no step ends faster than it (in the direction the plain
/// step would have gone), and the lane-wise step gives the scalar step's bits either way.
#[test]
fn double_integrator_speed_limit() {
    use flowmppi_core::math::lanes::LANES;
    use flowmppi_core::robot::LaneStates;
    let mut seed = 0x2545_f491_u32;
    let mut next = |scale: f32| {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        (seed as f32 / u32::MAX as f32 - 0.5) * 2.0 * scale
    };
    let free = DoubleIntegrator::default();
    assert_eq!(free.max_speed, f32::INFINITY, "the reference has no speed limit");
    let capped = DoubleIntegrator { max_speed: 1.5, ..DoubleIntegrator::default() };
    for _ in 0..2000 {
        let s = RobotState { pos: Vec2::new(next(5.0), next(5.0)), heading: 0.0, vel: Vec2::new(next(4.0), next(4.0)) };
        let a = Vec2::new(next(3.0), next(3.0));
        let plain = s.vel + free.limits.clamp(a) * DT;
        let f = free.step(&s, a);
        assert_eq!((f.vel.x.to_bits(), f.vel.y.to_bits()), (plain.x.to_bits(), plain.y.to_bits()));
        let c = capped.step(&s, a);
        assert_eq!(c.pos, f.pos, "the position integrates the old velocity");
        if plain.norm() <= 1.5 {
            assert_eq!(c.vel, plain, "under the limit nothing changes");
        } else {
            assert!((c.vel.norm() - 1.5).abs() < 1e-5, "at the limit: {}", c.vel.norm());
            assert!((c.vel.normalize() - plain.normalize()).norm() < 1e-5, "same direction");
        }
    }
    // A limit of zero or below holds the robot at rest; it never turns it round.
    let moving = RobotState { pos: Vec2::zeros(), heading: 0.0, vel: Vec2::new(1.0, -0.5) };
    for bad in [0.0, -1.0] {
        let m = DoubleIntegrator { max_speed: bad, ..DoubleIntegrator::default() };
        assert_eq!(m.step(&moving, Vec2::new(2.0, 2.0)).vel, Vec2::zeros(), "max_speed {bad}");
    }
    let nan = DoubleIntegrator { max_speed: f32::NAN, ..DoubleIntegrator::default() };
    assert_eq!(nan.step(&moving, Vec2::new(2.0, 2.0)), free.step(&moving, Vec2::new(2.0, 2.0)), "NaN never limits");
    // Lanes against scalar steps, bit for bit, with and without the limit.
    for m in [free, capped, DoubleIntegrator { max_speed: -1.0, ..DoubleIntegrator::default() }] {
        for _ in 0..200 {
            let states: Vec<RobotState> = (0..LANES)
                .map(|_| RobotState {
                    pos: Vec2::new(next(5.0), next(5.0)),
                    heading: 0.0,
                    vel: Vec2::new(next(4.0), next(4.0)),
                })
                .collect();
            let (ax, ay): (Vec<f32>, Vec<f32>) = (0..LANES).map(|_| (next(3.0), next(3.0))).unzip();
            let mut lanes = LaneStates::splat(&states[0]);
            for (l, s) in states.iter().enumerate() {
                (lanes.x[l], lanes.y[l], lanes.vx[l], lanes.vy[l]) = (s.pos.x, s.pos.y, s.vel.x, s.vel.y);
            }
            m.step_lanes(&mut lanes, &ax.clone().try_into().unwrap(), &ay.clone().try_into().unwrap());
            for (l, s) in states.iter().enumerate() {
                let one = m.step(s, Vec2::new(ax[l], ay[l]));
                let got = [lanes.x[l], lanes.y[l], lanes.vx[l], lanes.vy[l]].map(f32::to_bits);
                let want = [one.pos.x, one.pos.y, one.vel.x, one.vel.y].map(f32::to_bits);
                assert_eq!(got, want, "lane {l}, max_speed {}", m.max_speed);
            }
        }
    }
}

/// `track_lanes` gives every lane the controls of `track`, bit for bit, for every model:
/// spinning sequences that wrap the heading past ±π, NaN and infinite velocities, headings at
/// the edges, sequences of different lengths (which take the lane-by-lane path), and an
/// error for a non-finite start.
#[test]
fn track_lanes_equals_track_bit_for_bit() {
    use flowmppi_core::math::lanes::LANES;
    use flowmppi_core::{Error, Robot, RobotKind};
    let models: Vec<Robot> = [RobotKind::Unicycle, RobotKind::DoubleIntegrator, RobotKind::SingleIntegrator]
        .iter()
        .map(|k| k.model())
        .chain([Robot::Unicycle(Unicycle { offset: 0.25, ..Unicycle::default() })])
        .collect();
    let odd = [f32::NAN, f32::INFINITY, -f32::INFINITY, 0.0, -0.0, 1e30, 3.0, -2.5];
    for m in &models {
        for (case, heading) in [0.0f32, 3.1, -3.1, core::f32::consts::PI, 1e6].into_iter().enumerate() {
            for same_len in [true, false] {
                let start = RobotState { heading, ..RobotState::AT_REST_ORIGIN };
                let vel: Vec<Vec<Vec2>> = (0..LANES)
                    .map(|l| {
                        let n = if same_len { 60 } else { 20 + 7 * l };
                        (0..n)
                            .map(|t| {
                                let a = 0.9 * t as f32 + l as f32;
                                let mut v =
                                    Vec2::new(2.5 * a.cos() - 0.3 * l as f32, 2.5 * a.sin() + 0.1 * case as f32);
                                if (t + l) % 17 == 5 {
                                    v.x = odd[(t + l + case) % odd.len()];
                                }
                                v
                            })
                            .collect()
                    })
                    .collect();
                let mut want: Vec<Vec<Vec2>> = vel.iter().map(|v| vec![Vec2::zeros(); v.len()]).collect();
                for (v, c) in vel.iter().zip(want.iter_mut()) {
                    m.track(&start, v, c).unwrap();
                }
                let mut got: Vec<Vec<Vec2>> = vel.iter().map(|v| vec![Vec2::zeros(); v.len()]).collect();
                let velocities: [&[Vec2]; LANES] = core::array::from_fn(|l| &vel[l][..]);
                let lanes_of = |got: &mut Vec<Vec<Vec2>>, start: &RobotState| {
                    let mut it = got.iter_mut();
                    let mut controls: [&mut [Vec2]; LANES] = core::array::from_fn(|_| &mut it.next().unwrap()[..]);
                    m.track_lanes(start, &velocities, &mut controls)
                };
                lanes_of(&mut got, &start).unwrap();
                for l in 0..LANES {
                    for t in 0..vel[l].len() {
                        let (a, b) = (got[l][t], want[l][t]);
                        assert!(
                            a.x.to_bits() == b.x.to_bits() && a.y.to_bits() == b.y.to_bits(),
                            "{:?} heading {heading} lane {l} step {t}: {a:?} against {b:?}",
                            m.kind()
                        );
                    }
                }
                let bad = RobotState { heading: f32::NAN, ..start };
                assert_eq!(lanes_of(&mut got, &bad), Err(Error::InvalidRobotState));
            }
        }
    }
}
