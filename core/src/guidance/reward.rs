//! Guidance rewards of reward-guided CFM sampling, with exact gradients.
//!
//! Both rewards score a **single-integrator velocity sequence** `u_0 … u_{T−1}` in the
//! model's scaled, robot-relative frame ([`GuidanceScene`]): positions
//! `p_t = o + dt·Σ_{k≤t} u_k` from the sequence origin `o`, humans predicted at constant
//! velocity to the same instant, `q_i(t) = q_i + (t+1)·dt·v_i`.
//!
//! - [`cbf_reward`]: the control-barrier-function safety reward. Per human
//!   `h = ‖p − q‖² − r²`, `ḣ = 2(p − q)·(u − v)`, `c = min(0, ḣ + α·h)`; per step the
//!   [`TOP_K`] most violated humans are weighted `[5, 4, 3, 2, 1]` (worst first), and the steps
//!   are summed. `h` is polynomial, so a human exactly on the robot gives a finite value and
//!   a zero (not NaN) spatial gradient.
//! - [`goal_reward`]: `−‖p_{T−1} − g‖` (Euclidean, as the reference code; not squared). At the
//!   goal itself its gradient is defined as zero.
//!
//! Both rewards are ≤ 0. Their gradients with respect to `u` come from one adjoint sweep
//! through the cumulative sum: `∂R/∂u_k = ∂R_k/∂u_k + dt·Σ_{t≥k} ∂R_t/∂p_t`. The suffix sum
//! is formed as `S_total − prefix_k`, so the gradient needs no scratch buffer; in `f32` its
//! absolute rounding error is about `1e-7·‖S_total‖`, far below what guidance can feel.
//! The rewards are piecewise smooth (the `min` and the top-k choice switch); at a switch the
//! gradient is the one of the branch taken.

use crate::{ConfigError, Error, Scene, Vec2, math::lowest::LowestK, math::real::Real, scene::Human};
use nalgebra::Vector2;

mod batched;
pub use batched::cbf_reward_grad_lanes;

/// How many of the most violated humans count at each step.
pub const TOP_K: usize = 5;

/// Parameters of the guidance rewards. [`Default`] gives the reference values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GuidanceParams {
    /// Divisor from metres (and m/s) to model units: 10 in the reference.
    pub scale: f32,
    /// Safety radius r, metres (0.5).
    pub radius_m: f32,
    /// CBF class-K gain α, 1/s (1.0).
    pub alpha: f32,
    /// Weights of the most violated humans at each step, worst first ([5, 4, 3, 2, 1]).
    pub top_weights: [f32; TOP_K],
    /// Step length, seconds (0.1).
    pub dt: f32,
}

impl Default for GuidanceParams {
    fn default() -> Self {
        Self {
            scale: crate::prior::SCALE,
            radius_m: crate::COLLISION_RADIUS_M,
            alpha: 1.0,
            top_weights: [5.0, 4.0, 3.0, 2.0, 1.0],
            dt: crate::DT,
        }
    }
}

impl GuidanceParams {
    /// Checks that every value is finite, the scale and dt positive and the radius ≥ 0.
    ///
    /// # Errors
    /// The first field out of range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.scale.is_finite() && self.scale > 0.0) {
            return Err(ConfigError::GuidanceScale);
        }
        if !(self.radius_m.is_finite() && self.radius_m >= 0.0) {
            return Err(ConfigError::GuidanceRadius);
        }
        if !self.alpha.is_finite() {
            return Err(ConfigError::GuidanceAlpha);
        }
        if !self.top_weights.iter().all(|w| w.is_finite()) {
            return Err(ConfigError::GuidanceTopWeights);
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(ConfigError::GuidanceDt);
        }
        Ok(())
    }
}

/// A [`Scene`] seen from the sequence origin, in scaled model units.
///
/// The sequence may begin `lag` steps in the past (the inpainted control history): control
/// `t` then ends at time `(t + 1 − lag)·dt` from now, and `origin_m` is where the sequence
/// starts relative to the robot's current position (world axes, metres).
#[derive(Debug, Clone)]
pub struct GuidanceScene<const N: usize> {
    origin: Vec2,
    goal: Vec2,
    /// Humans, structure of arrays, scaled: positions at the sequence's start time and
    /// velocities. Slots past `n` hold a far-away, standing human that never violates, so
    /// the per-step loop runs over all `N` slots (a fixed trip count vectorises).
    qx: [f32; N],
    qy: [f32; N],
    vx: [f32; N],
    vy: [f32; N],
    n: usize,
    radius: f32,
    alpha: f32,
    weights: [f32; TOP_K],
    dt: f32,
}

impl<const N: usize> GuidanceScene<N> {
    /// Expresses `scene` relative to the robot, scaled by `1/params.scale`, world axes.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when `params` is not valid, [`Error::NonFiniteInput`] when
    /// `origin_m` is not finite.
    pub fn new(scene: &Scene<N>, params: &GuidanceParams, origin_m: Vec2, lag: usize) -> Result<Self, Error> {
        Self::in_frame(scene, params, origin_m, lag, 0.0)
    }

    /// Like [`GuidanceScene::new`], with the model's +x axis at angle `axis` (rad) in the
    /// world: world vectors are rotated by `−axis` before scaling. `origin_m` is in world axes.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] when `params` is not valid, [`Error::NonFiniteInput`] when
    /// `origin_m` or `axis` is not finite.
    pub fn in_frame(
        scene: &Scene<N>,
        params: &GuidanceParams,
        origin_m: Vec2,
        lag: usize,
        axis: f32,
    ) -> Result<Self, Error> {
        params.validate()?;
        if !(origin_m.x.is_finite() && origin_m.y.is_finite() && axis.is_finite()) {
            return Err(Error::NonFiniteInput);
        }
        let rot = WorldToModel::new(axis, params.scale);
        let robot = scene.robot().pos;
        let back = lag as f32 * params.dt;
        let (mut qx, mut qy) = ([crate::scene::FAR_AWAY; N], [crate::scene::FAR_AWAY; N]);
        let (mut vx, mut vy) = ([0.0; N], [0.0; N]);
        for (i, h) in scene.humans().iter().enumerate() {
            let q = rot.apply(h.pos - h.vel * back - robot);
            let v = rot.apply(h.vel);
            (qx[i], qy[i], vx[i], vy[i]) = (q.x, q.y, v.x, v.y);
        }
        Ok(Self {
            origin: rot.apply(origin_m),
            goal: rot.apply(scene.goal() - robot),
            qx,
            qy,
            vx,
            vy,
            n: scene.humans().len(),
            radius: params.radius_m / params.scale,
            alpha: params.alpha,
            weights: params.top_weights,
            dt: params.dt,
        })
    }

    /// The sequence origin, scaled, relative to the robot.
    pub fn origin(&self) -> Vec2 {
        self.origin
    }

    /// The goal, scaled, relative to the robot.
    pub fn goal(&self) -> Vec2 {
        self.goal
    }

    /// Human `i` at the sequence's start time, scaled: (position, velocity).
    pub fn human(&self, i: usize) -> Option<Human> {
        (i < self.n).then(|| Human::new(Vec2::new(self.qx[i], self.qy[i]), Vec2::new(self.vx[i], self.vy[i])))
    }

    /// Number of humans.
    pub fn human_count(&self) -> usize {
        self.n
    }
}

/// The map from world vectors (m, m/s) to model vectors: rotate by `−axis`, divide by `scale`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldToModel {
    cos: f32,
    sin: f32,
    inv_scale: f32,
    scale: f32,
}

impl WorldToModel {
    /// Model +x at angle `axis` (rad) in the world, lengths divided by `scale`.
    pub fn new(axis: f32, scale: f32) -> Self {
        Self { cos: libm::cosf(axis), sin: libm::sinf(axis), inv_scale: 1.0 / scale, scale }
    }

    /// World vector → model vector.
    #[inline]
    pub fn apply(&self, w: Vec2) -> Vec2 {
        Vec2::new(self.cos * w.x + self.sin * w.y, -self.sin * w.x + self.cos * w.y) * self.inv_scale
    }

    /// Model vector → world vector.
    #[inline]
    pub fn invert(&self, m: Vec2) -> Vec2 {
        Vec2::new(self.cos * m.x - self.sin * m.y, self.sin * m.x + self.cos * m.y) * self.scale
    }
}

#[inline]
fn v<F: Real>(x: Vec2) -> Vector2<F> {
    Vector2::new(F::of(x.x), F::of(x.y))
}

fn check<F: Real>(u: &[Vector2<F>], grad: Option<&[Vector2<F>]>) -> Result<(), Error> {
    if u.is_empty() {
        return Err(Error::EmptySequence);
    }
    if let Some(g) = grad
        && g.len() < u.len()
    {
        return Err(Error::BufferTooSmall);
    }
    if u.iter().any(|x| !(x.x.finite() && x.y.finite())) {
        return Err(Error::NonFiniteInput);
    }
    Ok(())
}

/// The CBF safety reward of `u` (scaled velocities), ≤ 0.
///
/// # Errors
/// [`Error::EmptySequence`] for an empty `u`, [`Error::NonFiniteInput`] when `u` holds a NaN
/// or an infinity.
pub fn cbf_reward<F: Real, const N: usize>(scene: &GuidanceScene<N>, u: &[Vector2<F>]) -> Result<F, Error> {
    check(u, None)?;
    Ok(cbf_impl(scene, u, None))
}

/// The CBF safety reward of `u` and its gradient, written to `grad[..u.len()]`.
///
/// # Errors
/// As [`cbf_reward`], and [`Error::BufferTooSmall`] when `grad` is shorter than `u`.
pub fn cbf_reward_grad<F: Real, const N: usize>(
    scene: &GuidanceScene<N>,
    u: &[Vector2<F>],
    grad: &mut [Vector2<F>],
) -> Result<F, Error> {
    check(u, Some(grad))?;
    Ok(cbf_impl(scene, u, Some(grad)))
}

fn cbf_impl<F: Real, const N: usize>(
    scene: &GuidanceScene<N>,
    u: &[Vector2<F>],
    mut grad: Option<&mut [Vector2<F>]>,
) -> F {
    let zero = F::zero();
    let two = F::of(2.0);
    let dt = F::of(scene.dt);
    let alpha = F::of(scene.alpha);
    let r2 = F::of(scene.radius) * F::of(scene.radius);
    let mut p = v::<F>(scene.origin);
    let mut total = zero;
    // Prefix sum of ∂R_t/∂p_t over t < k, and its final value S_total.
    let mut prefix = Vector2::<F>::zeros();
    let slots = scene.n.div_ceil(8).saturating_mul(8).min(N);
    for (t, ut) in u.iter().enumerate() {
        p += ut * dt;
        let tau = dt * F::of((t + 1) as f32);
        // Constraint values of the occupied slots rounded up to a multiple of 8 (vector code;
        // spare slots never violate), then the TOP_K most negative, if any is negative.
        let mut cs = [zero; N];
        let mut violated = 0u32;
        for (i, ci) in cs.iter_mut().enumerate().take(slots) {
            let (vx, vy) = (F::of(scene.vx[i]), F::of(scene.vy[i]));
            let dx = p.x - (F::of(scene.qx[i]) + vx * tau);
            let dy = p.y - (F::of(scene.qy[i]) + vy * tau);
            let hv = dx * dx + dy * dy - r2;
            let hdot = two * (dx * (ut.x - vx) + dy * (ut.y - vy));
            let c = hdot + alpha * hv;
            *ci = c;
            violated |= (c < zero) as u32;
        }
        let mut worst = LowestK::<F, TOP_K>::new(zero);
        if violated != 0 {
            for (i, &c) in cs.iter().enumerate().take(scene.n) {
                if c < zero {
                    worst.offer(c, i);
                }
            }
        }
        let mut gu = Vector2::<F>::zeros();
        let mut gp = Vector2::<F>::zeros();
        for (j, &(c, i)) in worst.as_slice().iter().enumerate() {
            let w = F::of(scene.weights[j]);
            total += w * c;
            if grad.is_some() {
                let hv = Vector2::new(F::of(scene.vx[i]), F::of(scene.vy[i]));
                let q = Vector2::new(F::of(scene.qx[i]), F::of(scene.qy[i])) + hv * tau;
                let d = p - q;
                gu += d * (two * w);
                gp += ((ut - hv) * two + d * (two * alpha)) * w;
            }
        }
        if let Some(g) = grad.as_deref_mut() {
            g[t] = gu - prefix * dt;
            prefix += gp;
        }
    }
    if let Some(g) = grad {
        for gt in g.iter_mut().take(u.len()) {
            *gt += prefix * dt;
        }
    }
    total
}

/// The goal reward `−‖p_{T−1} − g‖` of `u` (scaled velocities), ≤ 0.
///
/// # Errors
/// As [`cbf_reward`].
pub fn goal_reward<F: Real, const N: usize>(scene: &GuidanceScene<N>, u: &[Vector2<F>]) -> Result<F, Error> {
    check(u, None)?;
    Ok(goal_impl(scene, u, None))
}

/// The goal reward of `u` and its gradient, written to `grad[..u.len()]`.
///
/// The gradient is `−dt·(p_{T−1} − g)/‖p_{T−1} − g‖` for every step, and zero when the end
/// point is exactly on the goal.
///
/// # Errors
/// As [`cbf_reward_grad`].
pub fn goal_reward_grad<F: Real, const N: usize>(
    scene: &GuidanceScene<N>,
    u: &[Vector2<F>],
    grad: &mut [Vector2<F>],
) -> Result<F, Error> {
    check(u, Some(grad))?;
    Ok(goal_impl(scene, u, Some(grad)))
}

fn goal_impl<F: Real, const N: usize>(
    scene: &GuidanceScene<N>,
    u: &[Vector2<F>],
    grad: Option<&mut [Vector2<F>]>,
) -> F {
    let dt = F::of(scene.dt);
    let mut p = v::<F>(scene.origin);
    for ut in u {
        p += ut * dt;
    }
    let e = p - v::<F>(scene.goal);
    let n = e.norm();
    if let Some(g) = grad {
        let d = if n > F::zero() { -e * (dt / n) } else { Vector2::zeros() };
        for gt in g.iter_mut().take(u.len()) {
            *gt = d;
        }
    }
    -n
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Observation, RobotState};

    fn scene_with(humans: &[Human]) -> Scene<8> {
        let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(6.0, 6.0), humans };
        Scene::from_observation(&obs).unwrap()
    }

    #[test]
    fn human_on_the_robot_gives_finite_values_and_gradients() {
        let s = scene_with(&[Human::new(Vec2::zeros(), Vec2::zeros())]);
        let gs = GuidanceScene::new(&s, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
        let u = [Vector2::<f32>::zeros(); 10];
        let mut g = [Vector2::<f32>::zeros(); 10];
        let r = cbf_reward_grad(&gs, &u, &mut g).unwrap();
        assert!(r < 0.0 && r.is_finite());
        assert!(g.iter().all(|x| x.x.is_finite() && x.y.is_finite()));
        // Goal exactly reached: zero gradient, not NaN.
        let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::zeros(), humans: &[] };
        let s0 = Scene::<8>::from_observation(&obs).unwrap();
        let gs0 = GuidanceScene::new(&s0, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
        let r = goal_reward_grad(&gs0, &u, &mut g).unwrap();
        assert_eq!(r, 0.0);
        assert!(g.iter().all(|x| *x == Vector2::zeros()));
    }

    #[test]
    fn bad_input_is_an_error() {
        let s = scene_with(&[]);
        let gs = GuidanceScene::new(&s, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
        let mut u = [Vector2::<f32>::zeros(); 4];
        let mut g = [Vector2::<f32>::zeros(); 3];
        assert_eq!(cbf_reward_grad(&gs, &u, &mut g), Err(Error::BufferTooSmall));
        assert_eq!(cbf_reward::<f32, 8>(&gs, &[]), Err(Error::EmptySequence));
        u[2].x = f32::NAN;
        assert_eq!(cbf_reward(&gs, &u), Err(Error::NonFiniteInput));
        assert_eq!(goal_reward(&gs, &u), Err(Error::NonFiniteInput));
        let p = GuidanceParams { scale: 0.0, ..Default::default() };
        let e = GuidanceScene::new(&s, &p, Vec2::zeros(), 0).err();
        assert_eq!(e, Some(Error::InvalidConfig(crate::ConfigError::GuidanceScale)));
        let e = GuidanceScene::new(&s, &GuidanceParams::default(), Vec2::new(f32::NAN, 0.0), 0).err();
        assert_eq!(e, Some(Error::NonFiniteInput));
        let e = GuidanceScene::in_frame(&s, &GuidanceParams::default(), Vec2::zeros(), 0, f32::INFINITY).err();
        assert_eq!(e, Some(Error::NonFiniteInput));
    }

    #[test]
    fn only_top_k_count() {
        // Six identical humans on the robot: only the five weights 5+4+3+2+1 = 15 apply.
        let hs = [Human::new(Vec2::zeros(), Vec2::zeros()); 6];
        let s = scene_with(&hs);
        let gs = GuidanceScene::new(&s, &GuidanceParams::default(), Vec2::zeros(), 0).unwrap();
        let one = cbf_reward(
            &GuidanceScene::new(&scene_with(&hs[..1]), &GuidanceParams::default(), Vec2::zeros(), 0).unwrap(),
            &[Vector2::<f64>::zeros()],
        )
        .unwrap();
        let six = cbf_reward(&gs, &[Vector2::<f64>::zeros()]).unwrap();
        assert!((six - one / 5.0 * 15.0).abs() < 1e-12, "{six} {one}");
    }
}
