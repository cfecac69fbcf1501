//! MPPI costs: stage, terminal and the mode-selection score, in the world frame (metres).
//!
//! Stage cost of control `u_t`, with `p` the robot centre after it (time `(t+1)·dt`) and the
//! humans predicted to that same instant:
//! `w_goal·‖p − g‖ + w_prox·(1 + γ^t)·Σ_i min(c, exp(−β(‖p − q_i‖ − r))) + w_smooth·‖u_t − u_{t−1}‖`
//! with the reference values `w_goal = 0.1`, `w_prox = 100`, `γ = 0.99`, `β = 20`, `r = 0.5 m`,
//! `c = 1`, `w_smooth = 0.1` and `u_{−1}` given by the caller (0 in the reference). With the
//! reference's cap `c = 1` the penalty is flat inside the radius: a rollout that passes 0.1 m
//! from a human costs what one that grazes the radius does. A cap above 1 lets the penalty
//! keep growing inside the radius (`e^{βr}` = e^10 at the centre), so deeper is worse. Terminal cost
//! `w_term·‖p_T − g‖`, `w_term = 0.1`. The selection score adds
//! `w_sel·Σ_t ‖u_t − u*_t‖²` against the previous optimum (`w_sel = 0.1`).
//!
//! An optional speed term adds `w_speed·max(0, ‖v‖ − v_lim)` per step, with `v` the robot's
//! world-frame velocity after `u_t` (m/s), at the steps where some human is predicted within
//! `r_zone` of the robot centre (every step for `r_zone = ∞`): a robot that slows down near
//! people. Optionally `‖v‖` is replaced by the robot's velocity component towards the humans
//! in the zone, so that only driving at people costs. The reference has none (`w_speed = 0`,
//! and then the term is not computed, so the costs are the reference's bit for bit): its
//! double integrator has no speed limit, and from 2 m/s at ±2 m/s² it needs about 1 s and
//! 1 m to stop.
//!
//! An optional prediction margin widens the radius per human and step: human `i` at the end
//! of control `t` (look-ahead `τ_t = (t+1)·dt`) counts with radius
//! `r + min(m_max, k·max(0, s_i − s_0)·τ_t)`, `s_i` its predicted speed (m/s), `k` the gain
//! and `s_0` a speed below which a human gets no margin (0 by default: every moving human
//! gets one). A constant-velocity prediction is worse the farther it looks and the faster
//! the human goes, so the penalty keeps a margin that grows the same way. The reference has
//! none (`k = 0`, and then the costs are the reference's bit for bit).
//!
//! Controls are clamped to the robot's limits before they are rolled out, and a non-finite
//! control component becomes 0 there ([`crate::ControlLimits::clamp`]), so a NaN control
//! costs what a zero control does. Any other non-finite value (a NaN position, an overflowing
//! sum) makes the rollout cost `+∞`, so such a rollout gets zero MPPI weight.

use crate::{
    ConfigError, LaneStates, RobotModel, RobotState, Vec2,
    math::lanes::{self, LANES, Lanes},
    math::wide::{WIDE, Wide},
    scene::Prediction,
};

// The lane path's rows are whole `Wide`s (`crowd_proximity_lanes_with`).
const _: () = assert!(LANES == 1 || LANES.is_multiple_of(WIDE));

/// Weights and shape of the MPPI costs. [`Default`] gives the reference values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostParams {
    /// Weight of the distance to the goal at every step, 1/m.
    pub goal_weight: f32,
    /// Weight of the proximity penalty.
    pub proximity_weight: f32,
    /// Per-step decay γ of the proximity weight's extra term, `1 + γ^t`.
    pub proximity_decay: f32,
    /// Steepness β of the proximity penalty, 1/m.
    pub beta: f32,
    /// Radius r where the proximity penalty saturates at 1, metres.
    pub radius_m: f32,
    /// Weight of the control-smoothness term `‖u_t − u_{t−1}‖`.
    pub smooth_weight: f32,
    /// Weight of the terminal distance to the goal, 1/m.
    pub terminal_weight: f32,
    /// Weight of the squared distance to the previous optimum in the selection score.
    pub selection_weight: f32,
    /// Largest value of one human's proximity term (1 in the reference: flat inside the
    /// radius); at least 1.
    pub proximity_cap: f32,
    /// Weight of the robot's speed above [`CostParams::speed_limit_mps`] at every step where
    /// the term applies ([`CostParams::speed_zone_m`], [`CostParams::speed_towards_humans`]),
    /// 1/(m/s); 0 (the reference) leaves the term out.
    pub speed_weight: f32,
    /// Speed above which [`CostParams::speed_weight`] applies, m/s (world frame).
    pub speed_limit_mps: f32,
    /// The speed term applies at a step only when some human is predicted within this
    /// distance of the robot centre then, metres; `f32::INFINITY` applies it at every step.
    pub speed_zone_m: f32,
    /// Measure the speed towards the humans in the zone (the largest component of the
    /// robot's velocity towards one of them) instead of the speed itself: passing or leaving
    /// people costs nothing, driving at them does.
    pub speed_towards_humans: bool,
    /// Gain `k` of the prediction margin: human `i` at look-ahead `τ` (s) counts with radius
    /// `radius_m + min(prediction_margin_max_m, k·s_i·τ)`, `s_i` its predicted speed (m/s),
    /// so `k·s_i·τ` is a fraction `k` of the distance it is predicted to walk. Dimensionless;
    /// 0 (the reference) leaves the margin out.
    pub prediction_margin_gain: f32,
    /// Largest prediction margin, metres.
    pub prediction_margin_max_m: f32,
    /// Speed `s_0` (m/s, world frame) that a human's predicted speed must exceed before the
    /// prediction margin applies; the margin grows with the excess, `k·max(0, s_i − s_0)·τ`.
    /// 0 (the default) gives every moving human a margin; 2 leaves walkers (about 1.3 m/s)
    /// without one and gives it to runners and cyclists.
    pub prediction_margin_min_speed_mps: f32,
}

impl CostParams {
    /// The reference costs with a human's proximity penalty growing inside the radius up to
    /// 10⁴ (reached within 3.5 cm of the human's centre) instead of flat at 1: the part of
    /// the tuned default (`configs/default.toml`) every planner shares.
    pub fn tuned() -> Self {
        Self { proximity_cap: 10_000.0, ..Self::default() }
    }

    /// [`CostParams::tuned`] for `kind`: the double integrator's proximity penalty keeps a
    /// [`DI_COST_RADIUS_M`] margin instead of the collision radius, since it cannot turn or
    /// stop at once (`configs/default.toml`'s `[robot.double-integrator.cost]`).
    pub fn tuned_for(kind: crate::RobotKind) -> Self {
        match kind {
            crate::RobotKind::DoubleIntegrator => Self { radius_m: DI_COST_RADIUS_M, ..Self::tuned() },
            _ => Self::tuned(),
        }
    }
}

/// The proximity penalty's radius for the double integrator in the tuned default, metres:
/// 0.1 m more than [`crate::COLLISION_RADIUS_M`]. Chosen on fresh crowd scenes 4000–4599 (600
/// per cell, `results/2026-12-16-report/README.md`) by the project's rule (lowest collision %
/// plus mean reach m): CFM-MPPI* 1.83 % / 0.23 m → 1.17 % / 0.43 m (sfm) and
/// 2.33 % / 0.22 m → 0.83 % / 0.45 m (sfm-noisy); plain MPPI 13.2 % / 0.48 m → 10.2 % / 0.87 m.
pub const DI_COST_RADIUS_M: f32 = 0.6;

impl Default for CostParams {
    fn default() -> Self {
        Self {
            goal_weight: 0.1,
            proximity_weight: 100.0,
            proximity_decay: 0.99,
            beta: 20.0,
            radius_m: crate::COLLISION_RADIUS_M,
            smooth_weight: 0.1,
            terminal_weight: 0.1,
            selection_weight: 0.1,
            proximity_cap: 1.0,
            speed_weight: 0.0,
            speed_limit_mps: 2.0,
            speed_zone_m: f32::INFINITY,
            speed_towards_humans: false,
            prediction_margin_gain: 0.0,
            prediction_margin_max_m: 0.3,
            prediction_margin_min_speed_mps: 0.0,
        }
    }
}

/// The saturated exponential proximity penalty `min(1, exp(−β(d − r)))` of a distance `d`
/// (m): the reference's [`proximity_capped`] with cap 1. It is 1 for `d ≤ r`, decreases with
/// `d`, and is 1 (the worst) for a NaN distance.
#[inline]
pub fn proximity(d: f32, beta: f32, radius: f32) -> f32 {
    proximity_capped(d, beta, radius, 1.0)
}

/// The proximity penalty `min(cap, exp(−β(d − r)))` of a distance `d` (m), for `cap ≥ 1`: it
/// decreases with `d`, is at least 1 for `d ≤ r`, and is `cap` (the worst) for a NaN distance.
#[inline]
pub fn proximity_capped(d: f32, beta: f32, radius: f32, cap: f32) -> f32 {
    if d.is_nan() {
        return cap;
    }
    if d <= radius && cap <= 1.0 {
        return 1.0;
    }
    libm::expf(-beta * (d - radius)).min(cap)
}

impl CostParams {
    /// Checks every field: the weights finite and ≥ 0, β finite and positive, the radius
    /// finite and ≥ 0, the decay γ in [0, 1], the cap finite and ≥ 1, the speed limit finite
    /// and ≥ 0, the speed zone ≥ 0 (infinite allowed), the margin's gain, largest value and
    /// least speed finite and ≥ 0.
    ///
    /// # Errors
    /// The first field out of range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let weights =
            [self.goal_weight, self.proximity_weight, self.smooth_weight, self.terminal_weight, self.selection_weight];
        if !weights.iter().all(|w| w.is_finite() && *w >= 0.0) {
            return Err(ConfigError::CostWeight);
        }
        if !(self.beta.is_finite() && self.beta > 0.0) {
            return Err(ConfigError::CostBeta);
        }
        if !(self.radius_m.is_finite() && self.radius_m >= 0.0) {
            return Err(ConfigError::CostRadius);
        }
        if !(self.proximity_decay.is_finite() && (0.0..=1.0).contains(&self.proximity_decay)) {
            return Err(ConfigError::CostDecay);
        }
        if !(self.proximity_cap.is_finite() && self.proximity_cap >= 1.0) {
            return Err(ConfigError::CostCap);
        }
        if !(self.speed_weight.is_finite() && self.speed_weight >= 0.0) {
            return Err(ConfigError::CostSpeedWeight);
        }
        if !(self.speed_limit_mps.is_finite() && self.speed_limit_mps >= 0.0) {
            return Err(ConfigError::CostSpeedLimit);
        }
        if self.speed_zone_m.is_nan() || self.speed_zone_m < 0.0 {
            return Err(ConfigError::CostSpeedZone);
        }
        if !(self.prediction_margin_gain.is_finite() && self.prediction_margin_gain >= 0.0) {
            return Err(ConfigError::CostMarginGain);
        }
        if !(self.prediction_margin_max_m.is_finite() && self.prediction_margin_max_m >= 0.0) {
            return Err(ConfigError::CostMarginMax);
        }
        let s0 = self.prediction_margin_min_speed_mps;
        if !(s0.is_finite() && s0 >= 0.0) {
            return Err(ConfigError::CostMarginMinSpeed);
        }
        Ok(())
    }

    /// The stage cost of control `u` applied at plan step `t`, with `pos` the robot centre
    /// after it and `decay_t = γ^t` (passed in so a rollout needs no `powf`); without the
    /// speed term, which [`CostParams::speed_excess`] gives.
    #[inline]
    pub fn stage<const N: usize, const H: usize>(
        &self,
        pred: &Prediction<N, H>,
        t: usize,
        decay_t: f32,
        pos: Vec2,
        u: Vec2,
        u_prev: Vec2,
    ) -> f32 {
        self.goal_weight * crate::math::lanes::norm(pos - pred.goal())
            + self.proximity_weight * (1.0 + decay_t) * self.crowd_proximity(pred, t, pos)
            + self.smooth_weight * crate::math::lanes::norm(u - u_prev)
    }

    /// Whether the prediction margin is on (a positive gain and largest value).
    #[inline]
    fn has_margin(&self) -> bool {
        self.prediction_margin_gain > 0.0 && self.prediction_margin_max_m > 0.0
    }

    /// The proximity radius of human `i` at the end of control `t`, metres: `radius_m` plus
    /// the prediction margin `min(m_max, k·max(0, s_i − s_0)·(t+1)·dt)`. The speed `s_i` is
    /// the prediction's ([`Prediction::speed`]: its displacement over the first step, `0` with
    /// one step predicted), computed once per prediction; a non-finite one gives the largest
    /// margin. With `s_0 = 0` the excess is `s_i` itself, bit for bit.
    #[inline]
    fn margin_radius<const N: usize, const H: usize>(&self, pred: &Prediction<N, H>, t: usize, i: usize) -> f32 {
        let excess = pred.speed(i) - self.prediction_margin_min_speed_mps;
        // Not `max(0.0)`: that would turn a NaN speed into no margin instead of the largest.
        let excess = if excess < 0.0 { 0.0 } else { excess };
        let m = self.prediction_margin_gain * excess * ((t + 1) as f32 * crate::DT);
        // `min` of NaN is the other operand: a NaN speed takes the largest margin.
        self.radius_m + if m.is_nan() { self.prediction_margin_max_m } else { m.min(self.prediction_margin_max_m) }
    }

    /// How far a proximity term of radius `radius` (m) reaches, squared (m²): `radius + 30/β`;
    /// beyond it the term is below e^−30 ≈ 1e-13, under an f32 ulp of any stage cost.
    /// Infinite if that is not a finite positive distance.
    #[inline]
    fn reach2(&self, radius: f32) -> f32 {
        let reach = radius + 30.0 / self.beta;
        if reach.is_finite() && reach > 0.0 { reach * reach } else { f32::INFINITY }
    }

    /// `Σ_i min(c, exp(−β(‖p − q_i‖ − r_i)))` over the humans predicted at the end of control
    /// `t`, with `r_i = r` or, with the prediction margin on, human `i`'s widened radius.
    ///
    /// Beyond `r_i + 30/β` a term is below e^−30 ≈ 1e-13, under an f32 ulp of any stage cost,
    /// so it is skipped; a first pass asks whether any human is that near (a loop the
    /// compiler vectorises) and most steps end there.
    #[inline]
    pub fn crowd_proximity<const N: usize, const H: usize>(&self, pred: &Prediction<N, H>, t: usize, pos: Vec2) -> f32 {
        if self.has_margin() {
            return self.crowd_proximity_margin(pred, t, pos);
        }
        let reach2 = self.reach2(self.radius_m);
        let (xs, ys) = pred.slots(t);
        let mut near = 0u32;
        for i in 0..N {
            let (dx, dy) = (pos.x - xs[i], pos.y - ys[i]);
            near |= (dx * dx + dy * dy < reach2) as u32;
        }
        let (xs, ys) = pred.at(t);
        if near == 0 {
            return if pos.x.is_nan() || pos.y.is_nan() { f32::NAN } else { 0.0 };
        }
        let mut prox = 0.0;
        for (x, y) in xs.iter().zip(ys) {
            let (dx, dy) = (pos.x - x, pos.y - y);
            let d2 = dx * dx + dy * dy;
            if d2 < reach2 {
                prox += proximity_capped(crate::math::lanes::sqrt(d2), self.beta, self.radius_m, self.proximity_cap);
            }
        }
        prox
    }

    /// [`CostParams::crowd_proximity`] with the prediction margin: every human with its own
    /// radius and reach. Apart, so that the sum without the margin stays what it was.
    #[inline(never)]
    fn crowd_proximity_margin<const N: usize, const H: usize>(
        &self,
        pred: &Prediction<N, H>,
        t: usize,
        pos: Vec2,
    ) -> f32 {
        if pos.x.is_nan() || pos.y.is_nan() {
            return f32::NAN;
        }
        // A human beyond the widest reach adds nothing whatever its margin: its radius is not
        // computed.
        let widest = self.reach2(self.radius_m + self.prediction_margin_max_m);
        let (xs, ys) = pred.at(t);
        let mut prox = 0.0;
        for (i, (x, y)) in xs.iter().zip(ys).enumerate() {
            let (dx, dy) = (pos.x - x, pos.y - y);
            let d2 = dx * dx + dy * dy;
            if d2 < widest {
                let radius = self.margin_radius(pred, t, i);
                if d2 < self.reach2(radius) {
                    prox += proximity_capped(crate::math::lanes::sqrt(d2), self.beta, radius, self.proximity_cap);
                }
            }
        }
        prox
    }

    /// The speed term of step `t`: `w_speed·max(0, v − v_lim)` if some human is predicted
    /// within the speed zone of `pos` at the end of control `t`, else 0. `v` is the speed
    /// `‖vel‖` (m/s, world frame), or with [`CostParams::speed_towards_humans`] the largest
    /// component of `vel` towards a human in the zone (`vel·(q − p)/‖q − p‖`; the full speed
    /// for a human exactly at `pos`). Only called when `w_speed > 0`. A NaN velocity gives NaN
    /// in the plain mode and is ignored towards humans (its position is NaN too, and the
    /// proximity term makes that rollout `+∞`).
    // Not inlined: in the rollout loops it would cost the speed-term-off path registers.
    #[inline(never)]
    pub fn speed_excess<const N: usize, const H: usize>(
        &self,
        pred: &Prediction<N, H>,
        t: usize,
        pos: Vec2,
        vel: Vec2,
    ) -> f32 {
        let speed = crate::math::lanes::norm(vel);
        // No component exceeds the speed itself.
        if speed - self.speed_limit_mps <= 0.0 {
            return 0.0;
        }
        let zone2 = self.speed_zone_m * self.speed_zone_m;
        let (xs, ys) = pred.at(t);
        let v = if self.speed_towards_humans {
            let mut towards = f32::NEG_INFINITY;
            for (x, y) in xs.iter().zip(ys) {
                let (dx, dy) = (x - pos.x, y - pos.y);
                let d2 = dx * dx + dy * dy;
                if d2 < zone2 {
                    let c = if d2 > 0.0 { (vel.x * dx + vel.y * dy) / crate::math::lanes::sqrt(d2) } else { speed };
                    towards = towards.max(c);
                }
            }
            towards
        } else {
            let near = !self.speed_zone_m.is_finite()
                || xs.iter().zip(ys).any(|(x, y)| {
                    let (dx, dy) = (pos.x - x, pos.y - y);
                    dx * dx + dy * dy < zone2
                });
            if near { speed } else { f32::NEG_INFINITY }
        };
        let over = v - self.speed_limit_mps;
        if over > 0.0 || over.is_nan() { self.speed_weight * over } else { 0.0 }
    }

    /// [`CostParams::speed_excess`] of every lane of `s` at step `t`.
    #[inline(never)]
    fn speed_excess_lanes<const N: usize, const H: usize>(
        &self,
        pred: &Prediction<N, H>,
        t: usize,
        s: &LaneStates,
    ) -> Lanes {
        core::array::from_fn(|l| self.speed_excess(pred, t, Vec2::new(s.x[l], s.y[l]), Vec2::new(s.vx[l], s.vy[l])))
    }

    /// The terminal cost of the final position `pos`.
    #[inline]
    pub fn terminal<const N: usize, const H: usize>(&self, pred: &Prediction<N, H>, pos: Vec2) -> f32 {
        self.terminal_weight * crate::math::lanes::norm(pos - pred.goal())
    }

    /// Rolls `controls` out from the prediction's robot state and returns stage + terminal
    /// cost, `+∞` if it is not finite. `u_before` is the control before the first one
    /// (`u_{−1}`). Only the first `H` controls count. An empty sequence costs the terminal
    /// cost of the current position.
    pub fn rollout_cost<const N: usize, const H: usize, M: RobotModel + ?Sized>(
        &self,
        model: &M,
        pred: &Prediction<N, H>,
        controls: &[Vec2],
        u_before: Vec2,
    ) -> f32 {
        let mut s: RobotState = *pred.robot();
        let mut u_prev = u_before;
        let mut decay = 1.0f32;
        let mut total = 0.0f32;
        let limits = model.limits();
        let speed = self.speed_weight > 0.0;
        for (t, u) in controls.iter().take(H).enumerate() {
            let u = limits.clamp(*u);
            s = model.step(&s, u);
            let mut c = self.stage(pred, t, decay, s.pos, u, u_prev);
            if speed {
                c += self.speed_excess(pred, t, s.pos, s.vel);
            }
            total += c;
            u_prev = u;
            decay *= self.proximity_decay;
        }
        total += self.terminal(pred, s.pos);
        if total.is_finite() { total } else { f32::INFINITY }
    }

    /// [`CostParams::rollout_cost`] of [`LANES`] control sequences at once, bit for bit.
    ///
    /// Lane `l` scores `rows[l]`. Rows as long as `rows[0]` are rolled out together with
    /// lane-wise code; a row of any other length is scored by the scalar path, so the
    /// result never depends on how sequences are grouped.
    pub fn rollout_costs<const N: usize, const H: usize, M: RobotModel + ?Sized>(
        &self,
        model: &M,
        pred: &Prediction<N, H>,
        rows: &[&[Vec2]; LANES],
        u_before: Vec2,
    ) -> Lanes {
        if LANES == 1 {
            // No vector unit: the scalar rollout is the cheaper way to the same bits.
            return core::array::from_fn(|l| self.rollout_cost(model, pred, rows[l], u_before));
        }
        let h = rows[0].len().min(H);
        let limits = model.limits();
        let speed = self.speed_weight > 0.0;
        let goal = pred.goal();
        // ‖p − g‖ of every lane, as `(pos - goal).norm()` computes it.
        let goal_distance = |s: &LaneStates| {
            lanes::sqrtf::<LANES>(&core::array::from_fn(|l| {
                let (dx, dy) = (s.x[l] - goal.x, s.y[l] - goal.y);
                dx * dx + dy * dy
            }))
        };
        let mut s = LaneStates::splat(pred.robot());
        let (mut upx, mut upy) = ([u_before.x; LANES], [u_before.y; LANES]);
        let mut decay = 1.0f32;
        let mut total = [0.0f32; LANES];
        let same: [bool; LANES] = core::array::from_fn(|l| rows[l].len().min(H) == h);
        // Working rows of the proximity term, made once per rollout rather than once per step.
        let (mut d2, mut near_rows) = ([[0.0f32; LANES]; N], [0usize; N]);
        #[allow(clippy::needless_range_loop)] // `t` indexes every lane's row
        for t in 0..h {
            let (ux, uy): (Lanes, Lanes) = (
                core::array::from_fn(|l| if same[l] { rows[l][t].x } else { 0.0 }),
                core::array::from_fn(|l| if same[l] { rows[l][t].y } else { 0.0 }),
            );
            let (ux, uy) = limits.clamp_lanes(&ux, &uy);
            model.step_lanes(&mut s, &ux, &uy);
            let prox = self.crowd_proximity_lanes(pred, t, &s.x, &s.y, &mut d2, &mut near_rows);
            let dg = goal_distance(&s);
            let du = lanes::sqrtf::<LANES>(&core::array::from_fn(|l| {
                let (dx, dy) = (ux[l] - upx[l], uy[l] - upy[l]);
                dx * dx + dy * dy
            }));
            let wp = self.proximity_weight * (1.0 + decay);
            // Two loops, so that the reference's (speed term off) stays one vector sum.
            if speed {
                let v = self.speed_excess_lanes(pred, t, &s);
                for l in 0..LANES {
                    total[l] += self.goal_weight * dg[l] + wp * prox[l] + self.smooth_weight * du[l] + v[l];
                }
            } else {
                for l in 0..LANES {
                    total[l] += self.goal_weight * dg[l] + wp * prox[l] + self.smooth_weight * du[l];
                }
            }
            (upx, upy) = (ux, uy);
            decay *= self.proximity_decay;
        }
        let dg = goal_distance(&s);
        let mut out = [0.0f32; LANES];
        for l in 0..LANES {
            let c = total[l] + self.terminal_weight * dg[l];
            out[l] = if c.is_finite() { c } else { f32::INFINITY };
        }
        for l in 0..LANES {
            if !same[l] {
                out[l] = self.rollout_cost(model, pred, rows[l], u_before);
            }
        }
        out
    }

    /// [`CostParams::rollout_costs`] of `count` sequences, [`LANES`] at a time: calls
    /// `each(i, cost)` for `i` in `0..count`, in order, with sequence `row(i)`.
    pub fn for_each_rollout_cost<'r, const N: usize, const H: usize, M: RobotModel + ?Sized>(
        &self,
        model: &M,
        pred: &Prediction<N, H>,
        count: usize,
        row: impl Fn(usize) -> &'r [Vec2],
        u_before: Vec2,
        mut each: impl FnMut(usize, f32),
    ) {
        for first in (0..count).step_by(LANES) {
            // A short last group repeats its last row; those lanes are not reported.
            let rows: [&[Vec2]; LANES] = core::array::from_fn(|l| row((first + l).min(count - 1)));
            let costs = self.rollout_costs(model, pred, &rows, u_before);
            for (l, &c) in costs.iter().enumerate().take(count - first) {
                each(first + l, c);
            }
        }
    }

    /// [`CostParams::crowd_proximity`] of [`LANES`] positions at once, bit for bit.
    ///
    /// Distances of every (human, lane) pair first (vector code); the exponentials only for
    /// humans that some lane is within reach of, several humans at once. A lane adds exactly
    /// 0.0 for a human out of its reach, which leaves its sum unchanged. `d2` and `near_rows`
    /// are working space (their contents on entry do not matter).
    #[inline]
    fn crowd_proximity_lanes<const N: usize, const H: usize>(
        &self,
        pred: &Prediction<N, H>,
        t: usize,
        px: &Lanes,
        py: &Lanes,
        d2: &mut [[f32; LANES]; N],
        near_rows: &mut [usize; N],
    ) -> Lanes {
        // Two instances, so that the reference's (no margin) keeps its constant radius and
        // stays inlined into the rollout; the margin's is called.
        if self.has_margin() {
            self.crowd_proximity_lanes_margin(pred, t, px, py, d2, near_rows)
        } else {
            self.crowd_proximity_lanes_with::<N, H, false>(pred, t, px, py, d2, near_rows)
        }
    }

    /// [`CostParams::crowd_proximity_lanes`] with the prediction margin.
    #[inline(never)]
    fn crowd_proximity_lanes_margin<const N: usize, const H: usize>(
        &self,
        pred: &Prediction<N, H>,
        t: usize,
        px: &Lanes,
        py: &Lanes,
        d2: &mut [[f32; LANES]; N],
        near_rows: &mut [usize; N],
    ) -> Lanes {
        self.crowd_proximity_lanes_with::<N, H, true>(pred, t, px, py, d2, near_rows)
    }

    /// [`CostParams::crowd_proximity_lanes`] with (`MARGIN`) or without the prediction margin.
    #[inline(always)]
    fn crowd_proximity_lanes_with<const N: usize, const H: usize, const MARGIN: bool>(
        &self,
        pred: &Prediction<N, H>,
        t: usize,
        px: &Lanes,
        py: &Lanes,
        d2: &mut [[f32; LANES]; N],
        near_rows: &mut [usize; N],
    ) -> Lanes {
        let widest = if MARGIN { self.radius_m + self.prediction_margin_max_m } else { self.radius_m };
        let reach2 = self.reach2(widest);
        let cap = self.proximity_cap;
        let (xs, ys) = pred.slots(t);
        let n = pred.humans().min(N);
        // Squared distances of every (human, lane) pair, and which humans some lane is near.
        let mut count = 0;
        // Whole registers (LANES is 8 or 16 here: with one lane `rollout_costs` takes the
        // scalar path and never calls this): the distances of `WIDE` lanes, and one mask for
        // "any lane near".
        let (pxc, _) = px.as_chunks::<WIDE>();
        let (pyc, _) = py.as_chunks::<WIDE>();
        let reach = Wide::splat(reach2);
        for i in 0..n {
            let (qx, qy) = (Wide::splat(xs[i]), Wide::splat(ys[i]));
            let (row, _) = d2[i].as_chunks_mut::<WIDE>();
            let mut near = 0u32;
            for (k, r) in row.iter_mut().enumerate() {
                let (dx, dy) = (Wide::from_array(&pxc[k]) - qx, Wide::from_array(&pyc[k]) - qy);
                let d = dx * dx + dy * dy;
                *r = d.to_array();
                near |= d.lt_mask(reach);
            }
            near_rows[count] = i;
            count += (near != 0) as usize;
        }
        // The exponentials of ROWS near humans at a time (independent chains overlap), summed
        // per lane in human order; out-of-reach lanes get argument 0 and add nothing.
        const ROWS: usize = 4;
        let mut prox = [0.0f32; LANES];
        for chunk in near_rows[..count].chunks(ROWS) {
            // Each row's radius and reach: with the margin its human's, else the constants.
            let (mut radii, mut reaches) = ([self.radius_m; ROWS], [reach2; ROWS]);
            if MARGIN {
                for (r, &i) in chunk.iter().enumerate() {
                    radii[r] = self.margin_radius(pred, t, i);
                    reaches[r] = self.reach2(radii[r]);
                }
            }
            let radius = |j: usize| if MARGIN { radii[j / LANES] } else { self.radius_m };
            let reach = |j: usize| if MARGIN { reaches[j / LANES] } else { reach2 };
            // Whole rows copied (a short last chunk's missing rows are out of reach).
            let mut dd = [f32::INFINITY; ROWS * LANES];
            for (row, &i) in dd.chunks_exact_mut(LANES).zip(chunk) {
                row.copy_from_slice(&d2[i]);
            }
            let d = lanes::sqrtf(&dd);
            let arg: [f32; ROWS * LANES] =
                core::array::from_fn(|j| if dd[j] < reach(j) { -self.beta * (d[j] - radius(j)) } else { 0.0 });
            let e = lanes::expf(&arg);
            let term: [f32; ROWS * LANES] = core::array::from_fn(|j| {
                // With the reference's cap of 1 a lane inside the radius is exactly 1 (its
                // exponential is ≥ 1); a NaN exponential (NaN distance) gives the cap.
                let term = if d[j] <= radius(j) && cap <= 1.0 { 1.0 } else { e[j].min(cap) };
                if dd[j] < reach(j) { term } else { 0.0 }
            });
            for r in 0..chunk.len() {
                for l in 0..LANES {
                    prox[l] += term[r * LANES + l];
                }
            }
        }
        for l in 0..LANES {
            if px[l].is_nan() || py[l].is_nan() {
                prox[l] = f32::NAN;
            }
        }
        prox
    }

    /// `w_sel·Σ_t ‖u_t − u*_t‖²` over the common length of `controls` and `previous`.
    pub fn selection_smoothness(&self, controls: &[Vec2], previous: &[Vec2]) -> f32 {
        let s: f32 = controls.iter().zip(previous).map(|(a, b)| (a - b).norm_squared()).sum();
        self.selection_weight * s
    }

    /// The mode-selection score: rollout cost plus smoothness against the previous optimum.
    pub fn selection_score<const N: usize, const H: usize, M: RobotModel + ?Sized>(
        &self,
        model: &M,
        pred: &Prediction<N, H>,
        controls: &[Vec2],
        u_before: Vec2,
        previous: &[Vec2],
    ) -> f32 {
        self.selection_score_of(self.rollout_cost(model, pred, controls, u_before), controls, previous)
    }

    /// [`CostParams::selection_score`] of `controls` whose rollout cost is already known.
    pub fn selection_score_of(&self, rollout_cost: f32, controls: &[Vec2], previous: &[Vec2]) -> f32 {
        let c = rollout_cost + self.selection_smoothness(controls, previous);
        if c.is_finite() { c } else { f32::INFINITY }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Human, Observation, RobotKind};

    #[test]
    fn a_cap_above_one_keeps_the_penalty_growing_inside_the_radius() {
        let (b, r) = (20.0, 0.5);
        assert_eq!(proximity_capped(0.3, b, r, 1.0), 1.0, "the reference is flat inside");
        let mut last = 0.0;
        for k in (0..=60).rev() {
            let d = 0.01 * k as f32;
            let v = proximity_capped(d, b, r, 1e6);
            assert!(v > last, "deeper is worse: {d} gives {v} after {last}");
            last = v;
        }
        assert_eq!(proximity_capped(0.0, b, r, 100.0), 100.0, "at most the cap");
        assert_eq!(proximity_capped(f32::NAN, b, r, 7.0), 7.0, "NaN is the worst");
        let bad = CostParams { proximity_cap: 0.5, ..CostParams::default() };
        assert_eq!(bad.validate(), Err(ConfigError::CostCap));
    }

    #[test]
    fn proximity_shape() {
        assert_eq!(proximity(0.0, 20.0, 0.5), 1.0);
        assert_eq!(proximity(0.5, 20.0, 0.5), 1.0);
        assert_eq!(proximity(f32::NAN, 20.0, 0.5), 1.0);
        assert!(proximity(0.6, 20.0, 0.5) < 1.0);
        assert!(proximity(10.0, 20.0, 0.5) < 1e-30);
    }

    #[test]
    fn rollout_cost_prefers_clear_paths_and_is_finite() {
        let humans = [Human::new(Vec2::new(1.0, 0.0), Vec2::zeros())];
        let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(3.0, 0.0), humans: &humans };
        let scene = crate::Scene::<4>::from_observation(&obs).unwrap();
        let scene = Prediction::<4, 30>::from_scene(&scene);
        let m = RobotKind::SingleIntegrator.model();
        let p = CostParams::default();
        let straight = [Vec2::new(1.0, 0.0); 30];
        let mut around = [Vec2::new(1.0, 0.0); 30];
        for (t, u) in around.iter_mut().enumerate() {
            u.y = if t < 10 {
                1.0
            } else if t < 20 {
                -1.0
            } else {
                0.0
            };
        }
        let a = p.rollout_cost(&m, &scene, &straight, Vec2::zeros());
        let b = p.rollout_cost(&m, &scene, &around, Vec2::zeros());
        assert!(a.is_finite() && b.is_finite());
        assert!(b < a, "around {b} straight {a}");
        let nan = [Vec2::new(f32::NAN, 0.0); 3];
        assert!(p.rollout_cost(&m, &scene, &nan, Vec2::zeros()).is_finite());
    }

    /// The speed term adds `w·max(0, ‖v‖ − v_lim)` at exactly the steps where a human is
    /// within the zone, and nothing with weight 0 or outside the zone; bad values are refused.
    #[test]
    fn the_speed_term_charges_speed_above_the_limit_near_people_only() {
        let m = RobotKind::DoubleIntegrator.model();
        // A human standing 0.8 m beside the path, 2 m ahead; the robot accelerates at 2 m/s²
        // along x, so after step t it is at x = 0.01·t·(t+1) m with speed 0.2·(t+1) m/s.
        let q = Vec2::new(2.0, 0.8);
        let humans = [Human::new(q, Vec2::zeros())];
        let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(6.0, 0.0), humans: &humans };
        let pred = Prediction::<4, 20>::from_scene(&crate::Scene::<4>::from_observation(&obs).unwrap());
        let u = [Vec2::new(2.0, 0.0); 20];
        let base = CostParams::default();
        let c0 = base.rollout_cost(&m, &pred, &u, Vec2::zeros());
        let off = CostParams { speed_limit_mps: 0.1, speed_zone_m: 0.7, ..base };
        assert_eq!(off.rollout_cost(&m, &pred, &u, Vec2::zeros()).to_bits(), c0.to_bits(), "weight 0: no term");
        // Everywhere.
        let (w, lim) = (3.0f32, 1.0f32);
        let every = CostParams { speed_weight: w, speed_limit_mps: lim, ..base };
        let want: f32 = (0..20).map(|t| w * (0.2 * (t + 1) as f32 - lim).max(0.0)).sum();
        let got = every.rollout_cost(&m, &pred, &u, Vec2::zeros()) - c0;
        assert!((got - want).abs() < 1e-3 * want, "everywhere: {got} against {want}");
        // Within 1 m of the human only: a middle band of steps.
        let zone = CostParams { speed_zone_m: 1.0, ..every };
        let mut s = RobotState::AT_REST_ORIGIN;
        let mut want_zone = 0.0f32;
        for uu in &u {
            s = crate::RobotModel::step(&m, &s, *uu);
            if (s.pos - q).norm() < 1.0 {
                want_zone += w * (s.vel.norm() - lim).max(0.0);
            }
        }
        let got_zone = zone.rollout_cost(&m, &pred, &u, Vec2::zeros()) - c0;
        assert!(want_zone > 0.0 && want_zone < want);
        assert!((got_zone - want_zone).abs() < 1e-3 * want_zone, "zone: {got_zone} against {want_zone}");
        // The robot never comes within 0.7 m of the human: no term.
        let tiny = CostParams { speed_zone_m: 0.7, ..every };
        assert_eq!(tiny.rollout_cost(&m, &pred, &u, Vec2::zeros()).to_bits(), c0.to_bits(), "empty zone: no term");
        // Towards the human only: the same rollout charges the component of the velocity
        // towards it, less than the full speed while the human is off the path, and nothing
        // once the robot has passed it (x > 2).
        let towards = CostParams { speed_towards_humans: true, ..zone };
        let mut s = RobotState::AT_REST_ORIGIN;
        let mut want_towards = 0.0f32;
        for uu in &u {
            s = crate::RobotModel::step(&m, &s, *uu);
            let to = q - s.pos;
            if to.norm() < 1.0 {
                want_towards += w * (s.vel.dot(&to) / to.norm() - lim).max(0.0);
            }
        }
        let got_towards = towards.rollout_cost(&m, &pred, &u, Vec2::zeros()) - c0;
        assert!(want_towards > 0.0 && want_towards < want_zone, "{want_towards} against {want_zone}");
        assert!((got_towards - want_towards).abs() < 1e-3 * want_zone, "towards: {got_towards} against {want_towards}");
        // Driving straight away from the human costs nothing.
        let away = [Vec2::new(-2.0, 0.0); 20];
        let c_away = base.rollout_cost(&m, &pred, &away, Vec2::zeros());
        let everywhere_towards = CostParams { speed_towards_humans: true, ..every };
        assert_eq!(everywhere_towards.rollout_cost(&m, &pred, &away, Vec2::zeros()).to_bits(), c_away.to_bits());
        for (bad, err) in [
            (CostParams { speed_weight: -1.0, ..base }, ConfigError::CostSpeedWeight),
            (CostParams { speed_weight: f32::NAN, ..base }, ConfigError::CostSpeedWeight),
            (CostParams { speed_limit_mps: f32::INFINITY, ..base }, ConfigError::CostSpeedLimit),
            (CostParams { speed_limit_mps: -0.5, ..base }, ConfigError::CostSpeedLimit),
            (CostParams { speed_zone_m: f32::NAN, ..base }, ConfigError::CostSpeedZone),
            (CostParams { speed_zone_m: -1.0, ..base }, ConfigError::CostSpeedZone),
        ] {
            assert_eq!(bad.validate(), Err(err));
        }
        assert_eq!(CostParams { speed_zone_m: f32::INFINITY, ..every }.validate(), Ok(()));
    }

    /// The batched rollout equals the scalar one bit for bit: every robot, crowded and empty
    /// scenes, an unwrapped start heading, saturated and non-finite controls, rows of
    /// another length, with and without the prediction margin.
    #[test]
    fn rollout_costs_equal_the_scalar_cost() {
        use crate::rng::Gaussian;
        let mut g = Gaussian::new(5);
        let mut humans = [Human::new(Vec2::zeros(), Vec2::zeros()); 20];
        for (case, n) in [20usize, 20, 3, 0, 20, 12].into_iter().enumerate() {
            for h in humans.iter_mut().take(n) {
                *h = Human::new(
                    Vec2::new(1.5 * g.standard(), 1.5 * g.standard()),
                    Vec2::new(0.5 * g.standard(), 0.5 * g.standard()),
                );
            }
            let heading = [0.3, 7.0, -3.1, 3.0, -20.0, 1.0][case];
            let robot = RobotState { pos: Vec2::new(0.1, -0.2), heading, vel: Vec2::new(0.2, 0.1) };
            let obs = Observation { robot, goal: Vec2::new(4.0, 1.0), humans: &humans[..n] };
            let pred = Prediction::<20, 40>::from_scene(&crate::Scene::<20>::from_observation(&obs).unwrap());
            // Cases 1, 2, 4 and 5 switch the speed term on (everywhere, towards the humans
            // within 2 m, near people, in a zone no human is in).
            let p = CostParams {
                proximity_cap: [1.0, 50.0, 1.0, 1.0, 1e4, 3.0][case],
                speed_weight: [0.0, 2.0, 3.0, 0.0, 5.0, 1.0][case],
                speed_limit_mps: [2.0, 0.5, 0.3, 2.0, 1.0, 0.0][case],
                speed_zone_m: [f32::INFINITY, f32::INFINITY, 2.0, 1.0, 1.5, 0.0][case],
                speed_towards_humans: case == 2,
                // Cases 1, 3, 4 and 5 widen the radius with the prediction margin.
                prediction_margin_gain: [0.0, 0.3, 0.0, 0.5, 1.0, 0.2][case],
                prediction_margin_max_m: [0.3, 0.3, 0.3, 0.1, 2.0, 0.25][case],
                prediction_margin_min_speed_mps: [0.0, 0.0, 0.0, 0.4, 0.0, 0.6][case],
                ..CostParams::default()
            };
            for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator, RobotKind::SingleIntegrator] {
                let m = kind.model();
                let mut rows = [[Vec2::zeros(); 40]; LANES];
                for (l, r) in rows.iter_mut().enumerate() {
                    for u in r.iter_mut() {
                        *u = Vec2::new(0.8 + 1.5 * g.standard(), 1.5 * g.standard());
                    }
                    if l == 3 {
                        r[5] = Vec2::new(f32::NAN, f32::INFINITY);
                    }
                }
                let lens: [usize; LANES] = core::array::from_fn(|l| [40, 40, 40, 40, 17, 40, 0, 40][l % 8]);
                let refs: [&[Vec2]; LANES] = core::array::from_fn(|l| &rows[l][..lens[l]]);
                let ub = Vec2::new(0.3, -0.1);
                let got = p.rollout_costs(&m, &pred, &refs, ub);
                for l in 0..LANES {
                    let want = p.rollout_cost(&m, &pred, refs[l], ub);
                    assert_eq!(got[l].to_bits(), want.to_bits(), "case {case} {kind:?} lane {l}: {} vs {want}", got[l]);
                }
            }
        }
    }

    /// The prediction margin widens a moving human's radius by `k·speed·τ` up to its largest
    /// value and leaves a standing human's alone; off, the costs are the reference's bit for
    /// bit; a bad gain or largest value is named.
    #[test]
    fn the_prediction_margin_grows_with_the_humans_speed_and_the_look_ahead() {
        // A human walking at 1 m/s along +x from (0, 1) and one standing at (0, -5).
        let humans =
            [Human::new(Vec2::new(0.0, 1.0), Vec2::new(1.0, 0.0)), Human::new(Vec2::new(0.0, -5.0), Vec2::zeros())];
        let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(3.0, 0.0), humans: &humans };
        let pred = Prediction::<4, 40>::from_scene(&crate::Scene::<4>::from_observation(&obs).unwrap());
        let base = CostParams { proximity_cap: 1e4, ..CostParams::default() };
        let on = CostParams { prediction_margin_gain: 0.2, prediction_margin_max_m: 0.3, ..base };
        // Radii: 0.5 + min(0.3, 0.2·1·(t+1)·0.1) for the walker, 0.5 for the one standing.
        for t in [0usize, 4, 9, 14, 20, 39] {
            let want = 0.5 + (0.02 * (t + 1) as f32).min(0.3);
            let r = on.margin_radius(&pred, t, 0);
            assert!((r - want).abs() < 1e-5, "t {t}: radius {r} vs {want}");
            assert_eq!(on.margin_radius(&pred, t, 1), 0.5, "a standing human keeps the radius");
            // 0.6 m beside the walker's predicted position: its term is the plain one with
            // the widened radius.
            let (xs, ys) = pred.at(t);
            let pos = Vec2::new(xs[0], ys[0] - 0.6);
            let got = on.crowd_proximity(&pred, t, pos);
            let want_term = proximity_capped(0.6, on.beta, want, on.proximity_cap);
            assert!((got - want_term).abs() <= 1e-5 * want_term.max(1.0), "t {t}: {got} vs {want_term}");
            assert!(got >= base.crowd_proximity(&pred, t, pos), "the margin never lowers the penalty");
            // Beside the standing human nothing changes, bit for bit.
            let (xs, ys) = pred.at(t);
            let still = Vec2::new(xs[1] + 0.55, ys[1]);
            assert_eq!(on.crowd_proximity(&pred, t, still).to_bits(), base.crowd_proximity(&pred, t, still).to_bits());
        }
        // Off (gain 0, or largest margin 0): the reference's cost of any rollout, bit for bit.
        let m = RobotKind::Unicycle.model();
        let controls = [Vec2::new(1.0, 0.4); 40];
        let c = base.rollout_cost(&m, &pred, &controls, Vec2::zeros());
        for off in [
            CostParams { prediction_margin_max_m: 2.0, ..base },
            CostParams { prediction_margin_gain: 0.5, prediction_margin_max_m: 0.0, ..base },
        ] {
            assert_eq!(off.rollout_cost(&m, &pred, &controls, Vec2::zeros()).to_bits(), c.to_bits());
        }
        assert!(on.rollout_cost(&m, &pred, &controls, Vec2::zeros()) > c, "driving beside the walker costs more");
        // With one predicted step there is no speed to read: the radius stays.
        let short = Prediction::<4, 1>::from_scene(&crate::Scene::<4>::from_observation(&obs).unwrap());
        assert_eq!(on.margin_radius(&short, 0, 0), 0.5);
        for (bad, err) in [
            (CostParams { prediction_margin_gain: -0.1, ..base }, ConfigError::CostMarginGain),
            (CostParams { prediction_margin_gain: f32::NAN, ..base }, ConfigError::CostMarginGain),
            (CostParams { prediction_margin_gain: f32::INFINITY, ..base }, ConfigError::CostMarginGain),
            (CostParams { prediction_margin_max_m: -0.1, ..base }, ConfigError::CostMarginMax),
            (CostParams { prediction_margin_max_m: f32::INFINITY, ..base }, ConfigError::CostMarginMax),
            (CostParams { prediction_margin_min_speed_mps: -0.5, ..base }, ConfigError::CostMarginMinSpeed),
            (CostParams { prediction_margin_min_speed_mps: f32::NAN, ..base }, ConfigError::CostMarginMinSpeed),
            (CostParams { prediction_margin_min_speed_mps: f32::INFINITY, ..base }, ConfigError::CostMarginMinSpeed),
        ] {
            assert_eq!(bad.validate(), Err(err));
        }
        assert_eq!(on.validate(), Ok(()));
    }

    /// With a least speed `s_0`, the margin grows with the excess `max(0, s_i − s_0)`: a walker
    /// below it keeps the plain radius (its costs the margin-free ones, bit for bit), a
    /// cyclist above it gets `k·(s_i − s_0)·τ`; `s_0 = 0` is the plain margin, bit for bit.
    #[test]
    fn the_prediction_margin_spares_humans_slower_than_its_least_speed() {
        // A walker at 1.2 m/s from (0, 1), a cyclist at 4 m/s from (0, -2), both along +x.
        let humans = [
            Human::new(Vec2::new(0.0, 1.0), Vec2::new(1.2, 0.0)),
            Human::new(Vec2::new(0.0, -2.0), Vec2::new(4.0, 0.0)),
        ];
        let obs = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(3.0, 0.0), humans: &humans };
        let pred = Prediction::<4, 40>::from_scene(&crate::Scene::<4>::from_observation(&obs).unwrap());
        let base = CostParams { proximity_cap: 1e4, ..CostParams::default() };
        let plain = CostParams { prediction_margin_gain: 0.15, prediction_margin_max_m: 0.3, ..base };
        let fast = CostParams { prediction_margin_min_speed_mps: 2.0, ..plain };
        assert_eq!(fast.validate(), Ok(()));
        for t in [0usize, 3, 9, 19, 39] {
            let tau = (t + 1) as f32 * 0.1;
            assert_eq!(fast.margin_radius(&pred, t, 0), 0.5, "t {t}: the walker has no margin");
            let want = 0.5 + (0.15 * (pred.speed(1) - 2.0) * tau).min(0.3);
            let r = fast.margin_radius(&pred, t, 1);
            assert!((r - want).abs() < 1e-5, "t {t}: the cyclist's radius {r} vs {want}");
            assert!(r > 0.5, "t {t}: the cyclist has a margin");
            assert!(plain.margin_radius(&pred, t, 0) > 0.5, "t {t}: without s_0 the walker has one");
            let (xs, ys) = pred.at(t);
            let beside_walker = Vec2::new(xs[0], ys[0] + 0.55);
            assert_eq!(
                fast.crowd_proximity(&pred, t, beside_walker).to_bits(),
                base.crowd_proximity(&pred, t, beside_walker).to_bits(),
                "t {t}: beside the walker the costs are the margin-free ones"
            );
        }
        // Just under the walker's speed, the margin is the excess's: k·(1.2 − 1.0)·τ.
        let slow = CostParams { prediction_margin_min_speed_mps: 1.0, ..plain };
        for t in [0usize, 9, 39] {
            let want = 0.5 + 0.15 * (pred.speed(0) - 1.0) * (t + 1) as f32 * 0.1;
            let r = slow.margin_radius(&pred, t, 0);
            assert!((r - want).abs() < 1e-5 && r > 0.5, "t {t}: {r} vs {want}");
        }
    }

    /// The skipping sum equals, bit for bit, the plain sum over every human within reach,
    /// for several capacities and crowd sizes; a NaN position gives NaN.
    #[test]
    fn crowd_proximity_equals_the_plain_sum() {
        fn check<const N: usize>(n: usize) {
            let mut humans = [Human::new(Vec2::zeros(), Vec2::zeros()); 80];
            for (i, h) in humans.iter_mut().enumerate().take(n) {
                let a = i as f32 * 2.399;
                *h = Human::new(
                    Vec2::new(0.3 * i as f32 * libm::cosf(a), 0.2 * i as f32 * libm::sinf(a)),
                    Vec2::zeros(),
                );
            }
            let obs =
                Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(3.0, 0.0), humans: &humans[..n] };
            let pred = Prediction::<N, 2>::from_scene(&crate::Scene::<N>::from_observation(&obs).unwrap());
            for cap in [1.0, 20.0, 1e6] {
                let p = CostParams { proximity_cap: cap, ..CostParams::default() };
                let (xs, ys) = pred.at(0);
                for k in 0..400 {
                    let pos = Vec2::new(-6.0 + 0.03 * k as f32, 4.0 - 0.021 * k as f32);
                    let plain: f32 = xs
                        .iter()
                        .zip(ys)
                        .map(|(x, y)| {
                            let (dx, dy) = (pos.x - x, pos.y - y);
                            let d2 = dx * dx + dy * dy;
                            if d2 < 4.0 {
                                proximity_capped(crate::math::lanes::sqrt(d2), p.beta, p.radius_m, cap)
                            } else {
                                0.0
                            }
                        })
                        .fold(0.0, |a, b| if b == 0.0 { a } else { a + b });
                    assert_eq!(p.crowd_proximity(&pred, 0, pos).to_bits(), plain.to_bits(), "N {N} n {n} pos {pos:?}");
                }
                assert!(p.crowd_proximity(&pred, 0, Vec2::new(f32::NAN, 0.0)).is_nan());
            }
        }
        check::<20>(20);
        check::<32>(7);
        check::<64>(64);
        check::<80>(75);
        check::<4>(0);
    }
}
