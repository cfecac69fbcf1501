//! The CBF reward and gradient of [`LANES`] sequences at once, bit for bit as
//! [`cbf_reward_grad`](super::cbf_reward_grad) computes each one in `f32`.
//!
//! The sequences sit side by side in lanes ([`Wide`] registers), so the constraint values
//! of one human at one step are a few vector operations for all of them, and a human that no
//! lane violates (about nine in ten in the simulated crowd) costs nothing more. Every value is
//! formed with the same operations in the same order as the scalar code; each lane's
//! [`TOP_K`] most violated humans are kept in sorted slots across the lanes (a vector
//! insertion that keeps what the scalar code's [`LowestK`](crate::math::lowest::LowestK)
//! keeps: ascending, stable on ties, humans offered in order), and the sums run over the kept
//! humans worst first, so each lane's results are those of the scalar call.

use super::{GuidanceScene, TOP_K, check};
use crate::{
    Error, Vec2,
    math::lanes::{LANES, Lanes},
    math::wide::{WIDE, Wide},
};

/// The CBF rewards of `u[l][..len]` for every lane `l`, and their gradients, written to
/// `grad[l][..len]`; lane `l` gets exactly what
/// [`cbf_reward_grad`](super::cbf_reward_grad)`(scene, &u[l][..len], grad[l])` gives.
///
/// # Errors
/// [`Error::EmptySequence`] when `len` is 0, [`Error::BufferTooSmall`] when a row of `u` or
/// `grad` is shorter than `len`, [`Error::NonFiniteInput`] when a sequence holds a NaN or an
/// infinity.
pub fn cbf_reward_grad_lanes<const N: usize>(
    scene: &GuidanceScene<N>,
    u: &[&[Vec2]; LANES],
    len: usize,
    grad: &mut [&mut [Vec2]; LANES],
) -> Result<Lanes, Error> {
    if len == 0 {
        return Err(Error::EmptySequence);
    }
    for (ul, gl) in u.iter().zip(grad.iter()) {
        if ul.len() < len {
            return Err(Error::BufferTooSmall);
        }
        check(&ul[..len], Some(&gl[..]))?;
    }
    if LANES == 1 {
        // No vector unit: the scalar code is the same work.
        return Ok(core::array::from_fn(|l| super::cbf_impl(scene, &u[l][..len], Some(&mut grad[l][..len]))));
    }
    Ok(cbf_lanes(scene, u, len, grad))
}

// The violation masks below hold one bit per lane, and the lanes are whole `Wide`s.
const _: () = assert!(LANES <= 32 && (LANES == 1 || LANES.is_multiple_of(WIDE)));
const CHUNKS: usize = LANES / WIDE;

fn cbf_lanes<const N: usize>(
    scene: &GuidanceScene<N>,
    u: &[&[Vec2]; LANES],
    len: usize,
    grad: &mut [&mut [Vec2]; LANES],
) -> Lanes {
    let (dt, alpha) = (scene.dt, scene.alpha);
    let r2 = scene.radius * scene.radius;
    let two_alpha = 2.0 * alpha;
    let (zero, two, r2v, alphav) = (Wide::splat(0.0), Wide::splat(2.0), Wide::splat(r2), Wide::splat(alpha));
    let two_alphav = Wide::splat(two_alpha);
    let (mut px, mut py) = ([scene.origin.x; LANES], [scene.origin.y; LANES]);
    let mut total = [0.0f32; LANES];
    // Prefix sums of ∂R_t/∂p_t over t < k, and finally S_total (module docs of `reward`).
    let (mut prex, mut prey) = ([0.0f32; LANES], [0.0f32; LANES]);
    let inf = Wide::splat(f32::INFINITY);
    for t in 0..len {
        let ux: Lanes = core::array::from_fn(|l| u[l][t].x);
        let uy: Lanes = core::array::from_fn(|l| u[l][t].y);
        for l in 0..LANES {
            px[l] += ux[l] * dt;
            py[l] += uy[l] * dt;
        }
        let tau = dt * (t + 1) as f32;
        let wide = |a: &Lanes| -> [Wide; CHUNKS] {
            let (chunks, _) = a.as_chunks::<WIDE>();
            core::array::from_fn(|k| Wide::from_array(&chunks[k]))
        };
        let (pxv, pyv, uxv, uyv) = (wide(&px), wide(&py), wide(&ux), wide(&uy));
        let tauv = Wide::splat(tau);
        // The TOP_K most violated humans of each lane, as `LowestK` keeps them (ascending,
        // stable on ties), for all lanes at once: slot `j` of every lane in `keys[j]`, +inf
        // where a lane holds fewer, and the human's index (exact in `f32`) in `who[j]`. Only
        // a human that some lane violates is inserted; a lane that does not violate it
        // inserts +inf, which changes nothing.
        let mut keys = [[inf; CHUNKS]; TOP_K];
        let mut who = [[zero; CHUNKS]; TOP_K];
        for i in 0..scene.n {
            let (vx, vy) = (scene.vx[i], scene.vy[i]);
            let (qx, qy) = (scene.qx[i] + vx * tau, scene.qy[i] + vy * tau);
            let (qx, qy, vx, vy) = (Wide::splat(qx), Wide::splat(qy), Wide::splat(vx), Wide::splat(vy));
            let index = Wide::splat(i as f32);
            for k in 0..CHUNKS {
                let (dx, dy) = (pxv[k] - qx, pyv[k] - qy);
                let hv = dx * dx + dy * dy - r2v;
                let hdot = two * (dx * (uxv[k] - vx) + dy * (uyv[k] - vy));
                let c = hdot + alphav * hv;
                let violated = c.lt(zero);
                if violated.bits() == 0 {
                    continue;
                }
                let c = Wide::select(violated, c, inf);
                // Insertion into the sorted slots from the back: slot j takes slot j − 1's
                // entry where c is below it, else c where c is below slot j's.
                for j in (1..TOP_K).rev() {
                    let (before, here) = (c.lt(keys[j - 1][k]), c.lt(keys[j][k]));
                    keys[j][k] = Wide::select(before, keys[j - 1][k], Wide::select(here, c, keys[j][k]));
                    who[j][k] = Wide::select(before, who[j - 1][k], Wide::select(here, index, who[j][k]));
                }
                let first = c.lt(keys[0][k]);
                keys[0][k] = Wide::select(first, c, keys[0][k]);
                who[0][k] = Wide::select(first, index, who[0][k]);
            }
        }
        // Rewards and gradients of the kept humans, worst first, as the scalar code forms
        // them (`p − q` and `u − v` recomputed with the same operations). A lane without a
        // human in slot j adds +0.0, which leaves its sums as they are (a sum that starts at
        // +0.0 is never −0.0).
        for k in 0..CHUNKS {
            let mut tot = Wide::from_array(&total.as_chunks::<WIDE>().0[k]);
            let (mut gux, mut guy, mut gpx, mut gpy) = (zero, zero, zero, zero);
            for (j, &w) in scene.weights.iter().enumerate() {
                let kept = keys[j][k].lt(inf);
                if kept.bits() == 0 {
                    // Slots fill from the front: none of the later ones holds anything.
                    break;
                }
                let who = who[j][k].to_array();
                let gather = |a: &[f32; N]| {
                    Wide::from_array(&core::array::from_fn(|l| a.get(who[l] as usize).copied().unwrap_or(0.0)))
                };
                let (vx, vy, qx, qy) = (gather(&scene.vx), gather(&scene.vy), gather(&scene.qx), gather(&scene.qy));
                let dx = pxv[k] - (qx + vx * tauv);
                let dy = pyv[k] - (qy + vy * tauv);
                let (wv, w2) = (Wide::splat(w), Wide::splat(2.0 * w));
                let keep = |x: Wide| Wide::select(kept, x, zero);
                tot = tot + keep(wv * keys[j][k]);
                gux = gux + keep(dx * w2);
                guy = guy + keep(dy * w2);
                gpx = gpx + keep(((uxv[k] - vx) * two + dx * two_alphav) * wv);
                gpy = gpy + keep(((uyv[k] - vy) * two + dy * two_alphav) * wv);
            }
            total.as_chunks_mut::<WIDE>().0[k] = tot.to_array();
            let (gux, guy, gpx, gpy) = (gux.to_array(), guy.to_array(), gpx.to_array(), gpy.to_array());
            for s in 0..WIDE {
                let l = WIDE * k + s;
                grad[l][t] = Vec2::new(gux[s] - prex[l] * dt, guy[s] - prey[l] * dt);
                prex[l] += gpx[s];
                prey[l] += gpy[s];
            }
        }
    }
    for (l, g) in grad.iter_mut().enumerate() {
        let s = Vec2::new(prex[l] * dt, prey[l] * dt);
        for gt in g[..len].iter_mut() {
            *gt += s;
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        Human, Observation, RobotState, Scene, guidance::reward::GuidanceParams, guidance::reward::cbf_reward_grad,
        rng::Gaussian,
    };

    /// Lane by lane, the batched reward and gradient are the scalar ones, bit for bit: crowds
    /// from empty to full, humans on the robot, ties, more than TOP_K violated at a step,
    /// sequences of one step and of the longest horizon, rows longer than `len`.
    #[test]
    fn lanes_equal_the_scalar_reward_bit_for_bit() {
        let mut g = Gaussian::new(11);
        let mut violated_steps = 0;
        for (case, (n, len, spread)) in
            [(0usize, 80usize, 1.0f32), (1, 1, 0.1), (5, 17, 0.2), (20, 80, 0.3), (32, 80, 0.15), (32, 40, 0.02)]
                .into_iter()
                .enumerate()
        {
            let mut humans = [Human::default(); 32];
            for (i, h) in humans.iter_mut().enumerate().take(n) {
                h.pos = Vec2::new(g.standard(), g.standard()) * (10.0 * spread);
                h.vel = Vec2::new(g.standard(), g.standard());
                if case == 5 && i % 4 == 0 {
                    // Pairs of identical humans: equal constraint values (stable ties).
                    h.pos = Vec2::new(0.3, 0.1);
                    h.vel = Vec2::new(-0.5, 0.0);
                }
                if case == 2 && i == 0 {
                    h.pos = Vec2::zeros(); // on the robot
                }
            }
            let obs =
                Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(6.0, 1.0), humans: &humans[..n] };
            let scene = Scene::<32>::from_observation(&obs).unwrap();
            let gs = GuidanceScene::in_frame(&scene, &GuidanceParams::default(), Vec2::new(-0.3, 0.1), 3, 0.4).unwrap();
            let mut u = [[Vec2::zeros(); 90]; LANES];
            for row in u.iter_mut() {
                for x in row.iter_mut() {
                    *x = Vec2::new(0.1 + 0.1 * g.standard(), 0.1 * g.standard());
                }
            }
            let rows: [&[Vec2]; LANES] = core::array::from_fn(|l| &u[l][..]);
            let mut gl = [[Vec2::new(7.0, 7.0); 90]; LANES];
            let mut grads = gl.each_mut().map(|r| &mut r[..]);
            let totals = cbf_reward_grad_lanes(&gs, &rows, len, &mut grads).unwrap();
            for l in 0..LANES {
                let mut gs1 = [Vec2::zeros(); 90];
                let r = cbf_reward_grad(&gs, &u[l][..len], &mut gs1[..len]).unwrap();
                assert_eq!(totals[l].to_bits(), r.to_bits(), "case {case} lane {l}");
                for t in 0..len {
                    assert_eq!(gl[l][t].x.to_bits(), gs1[t].x.to_bits(), "case {case} lane {l} t {t}");
                    assert_eq!(gl[l][t].y.to_bits(), gs1[t].y.to_bits(), "case {case} lane {l} t {t}");
                }
                assert_eq!(gl[l][len..], [Vec2::new(7.0, 7.0); 90][len..], "nothing past len is written");
                violated_steps += (r < 0.0) as usize;
            }
        }
        assert!(violated_steps >= 4 * LANES, "the cases must exercise violations ({violated_steps})");
    }

    #[test]
    fn bad_input_is_an_error() {
        let scene = Scene::<4>::empty();
        let gs = GuidanceScene::new(&scene, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
        let u = [Vec2::zeros(); 5];
        let mut bad = u;
        bad[3].y = f32::INFINITY;
        let mut gl = [[Vec2::zeros(); 5]; LANES];
        let rows: [&[Vec2]; LANES] = core::array::from_fn(|_| &u[..]);
        let mut grads = gl.each_mut().map(|r| &mut r[..]);
        assert_eq!(cbf_reward_grad_lanes(&gs, &rows, 0, &mut grads), Err(Error::EmptySequence));
        assert_eq!(cbf_reward_grad_lanes(&gs, &rows, 6, &mut grads), Err(Error::BufferTooSmall));
        let mut rows_bad = rows;
        rows_bad[LANES - 1] = &bad;
        assert_eq!(cbf_reward_grad_lanes(&gs, &rows_bad, 5, &mut grads), Err(Error::NonFiniteInput));
        let mut short = [Vec2::zeros(); 4];
        grads[0] = &mut short;
        assert_eq!(cbf_reward_grad_lanes(&gs, &rows, 5, &mut grads), Err(Error::BufferTooSmall));
    }
}
