//! MPPI costs: stage, terminal and the mode-selection score, in the world frame (metres).
//!
//! Stage cost of control `u_t`, with `p` the robot centre after it (time `(t+1)·dt`) and the
//! humans predicted to that same instant:
//! `w_goal·‖p − g‖ + w_prox·(1 + γ^t)·Σ_i min(1, exp(−β(‖p − q_i‖ − r))) + w_smooth·‖u_t − u_{t−1}‖`
//! with the reference values `w_goal = 0.1`, `w_prox = 100`, `γ = 0.99`, `β = 20`, `r = 0.5 m`,
//! `w_smooth = 0.1` and `u_{−1}` given by the caller (0 in the reference). Terminal cost
//! `w_term·‖p_T − g‖`, `w_term = 0.1`. The selection score adds
//! `w_sel·Σ_t ‖u_t − u*_t‖²` against the previous optimum (`w_sel = 0.1`).
//!
//! A NaN anywhere makes a cost `+∞`, so such a rollout gets zero MPPI weight.

use crate::{RobotModel, RobotState, Scene, Vec2};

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
}

impl Default for CostParams {
    fn default() -> Self {
        Self {
            goal_weight: 0.1,
            proximity_weight: 100.0,
            proximity_decay: 0.99,
            beta: 20.0,
            radius_m: 0.5,
            smooth_weight: 0.1,
            terminal_weight: 0.1,
            selection_weight: 0.1,
        }
    }
}

/// The saturated exponential proximity penalty `min(1, exp(−β(d − r)))` of a distance `d`
/// (m). It is 1 for `d ≤ r`, decreases with `d`, and is 1 (the worst) for a NaN distance.
#[inline]
pub fn proximity(d: f32, beta: f32, radius: f32) -> f32 {
    if d.is_nan() || d <= radius {
        return 1.0;
    }
    libm::expf(-beta * (d - radius)).min(1.0)
}

impl CostParams {
    /// The stage cost of control `u` applied at plan step `t`, with `pos` the robot centre
    /// after it and `decay_t = γ^t` (passed in so a rollout needs no `powf`).
    #[inline]
    pub fn stage<const N: usize>(
        &self,
        scene: &Scene<N>,
        t: usize,
        decay_t: f32,
        pos: Vec2,
        u: Vec2,
        u_prev: Vec2,
    ) -> f32 {
        let mut prox = 0.0;
        for h in scene.humans() {
            let d = (pos - h.predict(t + 1)).norm();
            prox += proximity(d, self.beta, self.radius_m);
        }
        self.goal_weight * (pos - scene.goal()).norm()
            + self.proximity_weight * (1.0 + decay_t) * prox
            + self.smooth_weight * (u - u_prev).norm()
    }

    /// The terminal cost of the final position `pos`.
    #[inline]
    pub fn terminal<const N: usize>(&self, scene: &Scene<N>, pos: Vec2) -> f32 {
        self.terminal_weight * (pos - scene.goal()).norm()
    }

    /// Rolls `controls` out from the scene's robot state and returns stage + terminal cost,
    /// `+∞` if it is not finite. `u_before` is the control before the first one (`u_{−1}`).
    /// An empty sequence costs the terminal cost of the current position.
    pub fn rollout_cost<const N: usize, M: RobotModel + ?Sized>(
        &self,
        model: &M,
        scene: &Scene<N>,
        controls: &[Vec2],
        u_before: Vec2,
    ) -> f32 {
        let mut s: RobotState = *scene.robot();
        let mut u_prev = u_before;
        let mut decay = 1.0f32;
        let mut total = 0.0f32;
        for (t, u) in controls.iter().enumerate() {
            let u = model.limits().clamp(*u);
            s = model.step(&s, u);
            total += self.stage(scene, t, decay, s.pos, u, u_prev);
            u_prev = u;
            decay *= self.proximity_decay;
        }
        total += self.terminal(scene, s.pos);
        if total.is_finite() { total } else { f32::INFINITY }
    }

    /// `w_sel·Σ_t ‖u_t − u*_t‖²` over the common length of `controls` and `previous`.
    pub fn selection_smoothness(&self, controls: &[Vec2], previous: &[Vec2]) -> f32 {
        let s: f32 = controls.iter().zip(previous).map(|(a, b)| (a - b).norm_squared()).sum();
        self.selection_weight * s
    }

    /// The mode-selection score: rollout cost plus smoothness against the previous optimum.
    pub fn selection_score<const N: usize, M: RobotModel + ?Sized>(
        &self,
        model: &M,
        scene: &Scene<N>,
        controls: &[Vec2],
        u_before: Vec2,
        previous: &[Vec2],
    ) -> f32 {
        let c = self.rollout_cost(model, scene, controls, u_before) + self.selection_smoothness(controls, previous);
        if c.is_finite() { c } else { f32::INFINITY }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Human, Observation, RobotKind};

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
        let scene = Scene::<4>::from_observation(&obs).unwrap();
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
}
