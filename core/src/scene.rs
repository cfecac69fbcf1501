//! What the planner sees: the robot, its goal and the humans around it, in the world frame.
//!
//! [`Scene`] holds at most `N` humans. With more humans in the [`Observation`] than that,
//! it keeps the `N` nearest to the robot (ties broken by the order of the observation) and
//! counts the rest in [`SceneReport::over_capacity`]. Humans are predicted at constant
//! velocity: `p_i(k) = p_i + k·v_i·dt` for time `k·dt` from now.

use crate::{DT, Error, Vec2, robot::RobotState};
use heapless::Vec as HVec;

/// One human: position (m) and velocity (m/s), world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Human {
    /// Position, metres, world frame.
    pub pos: Vec2,
    /// Velocity, m/s, world frame.
    pub vel: Vec2,
}

impl Human {
    /// A human at `pos` (m) moving at `vel` (m/s).
    pub const fn new(pos: Vec2, vel: Vec2) -> Self {
        Self { pos, vel }
    }

    /// Constant-velocity prediction `k` steps of [`DT`] ahead (`k = 0` is now).
    #[inline]
    pub fn predict(&self, k: usize) -> Vec2 {
        self.pos + self.vel * (k as f32 * DT)
    }
}

/// One observation of the world, borrowed from the caller: nothing is copied until a
/// [`Scene`] is built from it.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// The robot's current state, world frame.
    pub robot: RobotState,
    /// The goal position, metres, world frame.
    pub goal: Vec2,
    /// Every observed human, in any order and any number.
    pub humans: &'a [Human],
}

/// What building a [`Scene`] did with the observed humans.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SceneReport {
    /// Humans kept in the scene.
    pub kept: usize,
    /// Humans dropped because the scene was full and they were farther than the kept ones.
    pub over_capacity: usize,
    /// Humans dropped because their position was NaN or infinite (nothing is known of them).
    pub invalid_position: usize,
    /// Humans kept with velocity set to zero because their velocity was NaN or infinite
    /// (they are then predicted to stand still).
    pub invalid_velocity: usize,
}

/// The planner's fixed-capacity view of the world: robot, goal, and the `N` nearest humans.
#[derive(Debug, Clone)]
pub struct Scene<const N: usize> {
    robot: RobotState,
    goal: Vec2,
    humans: HVec<Human, N>,
    /// Squared distance to the robot of each kept human, same order as `humans`.
    dist2: HVec<f32, N>,
    report: SceneReport,
}

impl<const N: usize> Scene<N> {
    /// An empty scene: the robot at the origin, at rest, with its goal at the origin.
    pub const fn empty() -> Self {
        Self {
            robot: RobotState::AT_REST_ORIGIN,
            goal: Vec2::new(0.0, 0.0),
            humans: HVec::new(),
            dist2: HVec::new(),
            report: SceneReport { kept: 0, over_capacity: 0, invalid_position: 0, invalid_velocity: 0 },
        }
    }

    /// Builds a scene from an observation.
    ///
    /// # Errors
    /// [`Error::InvalidRobotState`] when the robot state is not finite, [`Error::InvalidGoal`]
    /// when the goal is not finite. Bad humans are not errors: see [`SceneReport`].
    pub fn from_observation(obs: &Observation<'_>) -> Result<Self, Error> {
        let mut s = Self::empty();
        s.update(obs)?;
        Ok(s)
    }

    /// Rebuilds this scene in place from an observation (no copy of the struct).
    ///
    /// On error the scene is left empty of humans, with its previous robot and goal.
    ///
    /// # Errors
    /// As [`Scene::from_observation`].
    pub fn update(&mut self, obs: &Observation<'_>) -> Result<(), Error> {
        self.humans.clear();
        self.dist2.clear();
        self.report = SceneReport::default();
        if !obs.robot.is_finite() {
            return Err(Error::InvalidRobotState);
        }
        if !(obs.goal.x.is_finite() && obs.goal.y.is_finite()) {
            return Err(Error::InvalidGoal);
        }
        self.robot = obs.robot;
        self.goal = obs.goal;
        for h in obs.humans {
            self.offer(*h);
        }
        self.report.kept = self.humans.len();
        Ok(())
    }

    /// Offers one human: kept if there is room or if it is nearer than the farthest kept one.
    fn offer(&mut self, mut h: Human) {
        if !(h.pos.x.is_finite() && h.pos.y.is_finite()) {
            self.report.invalid_position += 1;
            return;
        }
        if !(h.vel.x.is_finite() && h.vel.y.is_finite()) {
            self.report.invalid_velocity += 1;
            h.vel = Vec2::zeros();
        }
        let d2 = (h.pos - self.robot.pos).norm_squared();
        // A position so far away that its squared distance overflows counts as farthest.
        let d2 = if d2.is_finite() { d2 } else { f32::MAX };
        if N == 0 {
            self.report.over_capacity += 1;
            return;
        }
        if self.humans.len() < N {
            // Capacity is checked above, so neither push can fail; ignore the Result safely.
            let _ = self.humans.push(h);
            let _ = self.dist2.push(d2);
            return;
        }
        // Full: replace the farthest if this one is strictly nearer (the earlier one wins ties).
        let mut far = 0;
        for (i, &d) in self.dist2.iter().enumerate() {
            if d >= self.dist2[far] {
                far = i;
            }
        }
        self.report.over_capacity += 1;
        if d2 < self.dist2[far] {
            self.humans[far] = h;
            self.dist2[far] = d2;
        }
    }

    /// The robot's state, world frame.
    pub fn robot(&self) -> &RobotState {
        &self.robot
    }

    /// The goal, metres, world frame.
    pub fn goal(&self) -> Vec2 {
        self.goal
    }

    /// The kept humans (at most `N`), in observation order except where a nearer human
    /// replaced a farther one.
    pub fn humans(&self) -> &[Human] {
        &self.humans
    }

    /// What was kept and dropped when the scene was built.
    pub fn report(&self) -> SceneReport {
        self.report
    }

    /// The capacity `N`.
    pub const fn capacity(&self) -> usize {
        N
    }
}

impl<const N: usize> Default for Scene<N> {
    fn default() -> Self {
        Self::empty()
    }
}

/// Coordinate (m) of the unused slots of a [`Prediction`]: far enough that every distance
/// to it is far beyond any cost's reach, small enough that its square stays finite in f32.
pub const FAR_AWAY: f32 = 1.0e15;

/// A scene's humans predicted at constant velocity for `H` steps, laid out for the MPPI cost:
/// `x(t)[i], y(t)[i]` is human `i` at time `(t+1)·dt` (where control `t` ends), world frame,
/// metres; plus the robot state and goal it was built with.
#[derive(Debug, Clone)]
pub struct Prediction<const N: usize, const H: usize> {
    robot: RobotState,
    goal: Vec2,
    n: usize,
    x: [[f32; N]; H],
    y: [[f32; N]; H],
    /// Each human's predicted speed, m/s: its displacement over the first predicted step
    /// (slots 0 to 1) over `dt`; 0 with fewer than two steps and in unused slots.
    speed: [f32; N],
}

impl<const N: usize, const H: usize> Default for Prediction<N, H> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const H: usize> Prediction<N, H> {
    /// No humans, robot at rest at the origin, goal at the origin.
    pub const fn new() -> Self {
        Self {
            robot: RobotState::AT_REST_ORIGIN,
            goal: Vec2::new(0.0, 0.0),
            n: 0,
            x: [[FAR_AWAY; N]; H],
            y: [[FAR_AWAY; N]; H],
            speed: [0.0; N],
        }
    }

    /// Predicts every human of `scene` over all `H` steps.
    pub fn update(&mut self, scene: &Scene<N>) {
        self.robot = *scene.robot();
        self.goal = scene.goal();
        self.n = scene.humans().len();
        for (t, (xs, ys)) in self.x.iter_mut().zip(self.y.iter_mut()).enumerate() {
            let tau = (t + 1) as f32 * DT;
            for (i, h) in scene.humans().iter().enumerate() {
                xs[i] = h.pos.x + h.vel.x * tau;
                ys[i] = h.pos.y + h.vel.y * tau;
            }
            // Unused slots hold a point so far away that no cost ever sees it, so that cost
            // loops can run over all N slots (a fixed trip count vectorises).
            xs[self.n..].fill(FAR_AWAY);
            ys[self.n..].fill(FAR_AWAY);
        }
        self.speed = [0.0; N];
        if let (Some((x0, y0)), Some((x1, y1))) = (self.x.first().zip(self.y.first()), self.x.get(1).zip(self.y.get(1)))
        {
            for (i, s) in self.speed.iter_mut().enumerate().take(self.n) {
                let (dx, dy) = (x1[i] - x0[i], y1[i] - y0[i]);
                *s = crate::math::lanes::sqrt(dx * dx + dy * dy) * (1.0 / DT);
            }
        }
    }

    /// Human `i`'s predicted speed (m/s; see the field), 0 past [`Prediction::humans`].
    #[inline]
    pub fn speed(&self, i: usize) -> f32 {
        self.speed.get(i).copied().unwrap_or(0.0)
    }

    /// All `N` slots at the end of control `t`; slots past [`Prediction::humans`] hold
    /// [`FAR_AWAY`].
    #[inline]
    pub fn slots(&self, t: usize) -> (&[f32; N], &[f32; N]) {
        let t = t.min(H.saturating_sub(1));
        (&self.x[t], &self.y[t])
    }

    /// A prediction of `scene`.
    pub fn from_scene(scene: &Scene<N>) -> Self {
        let mut p = Self::new();
        p.update(scene);
        p
    }

    /// The humans' positions at the end of control `t` (`t < H`), as x and y slices.
    #[inline]
    pub fn at(&self, t: usize) -> (&[f32], &[f32]) {
        let t = t.min(H.saturating_sub(1));
        match (self.x.get(t), self.y.get(t)) {
            (Some(x), Some(y)) => (&x[..self.n], &y[..self.n]),
            _ => (&[], &[]),
        }
    }

    /// The robot state the prediction starts from.
    pub fn robot(&self) -> &RobotState {
        &self.robot
    }

    /// The goal, metres, world frame.
    pub fn goal(&self) -> Vec2 {
        self.goal
    }

    /// Number of humans.
    pub fn humans(&self) -> usize {
        self.n
    }

    /// Steps predicted (`H`).
    pub const fn steps(&self) -> usize {
        H
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(humans: &[Human]) -> Observation<'_> {
        Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(6.0, 6.0), humans }
    }

    #[test]
    fn keeps_the_nearest_when_over_capacity() {
        let hs: [Human; 6] = core::array::from_fn(|i| {
            // distances 5, 1, 4, 2, 6, 3
            let d = [5.0, 1.0, 4.0, 2.0, 6.0, 3.0][i];
            Human::new(Vec2::new(d, 0.0), Vec2::zeros())
        });
        let s = Scene::<3>::from_observation(&obs(&hs)).unwrap();
        let mut d: [f32; 3] = core::array::from_fn(|i| s.humans()[i].pos.x);
        d.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(d, [1.0, 2.0, 3.0]);
        assert_eq!(s.report().kept, 3);
        assert_eq!(s.report().over_capacity, 3);
    }

    #[test]
    fn zero_humans_and_zero_capacity() {
        let s = Scene::<4>::from_observation(&obs(&[])).unwrap();
        assert!(s.humans().is_empty());
        let h = [Human::new(Vec2::new(1.0, 1.0), Vec2::zeros())];
        let s = Scene::<0>::from_observation(&obs(&h)).unwrap();
        assert!(s.humans().is_empty());
        assert_eq!(s.report().over_capacity, 1);
    }

    #[test]
    fn bad_values_are_reported_not_kept() {
        let hs = [
            Human::new(Vec2::new(f32::NAN, 0.0), Vec2::zeros()),
            Human::new(Vec2::new(1.0, f32::INFINITY), Vec2::zeros()),
            Human::new(Vec2::new(1.0, 1.0), Vec2::new(f32::NAN, 0.0)),
            Human::new(Vec2::new(3.0e38, 3.0e38), Vec2::zeros()),
        ];
        let s = Scene::<8>::from_observation(&obs(&hs)).unwrap();
        assert_eq!(s.report().invalid_position, 2);
        assert_eq!(s.report().invalid_velocity, 1);
        assert_eq!(s.humans().len(), 2);
        assert_eq!(s.humans()[0].vel, Vec2::zeros());

        let mut o = obs(&[]);
        o.goal.x = f32::NAN;
        assert_eq!(Scene::<2>::from_observation(&o).unwrap_err(), Error::InvalidGoal);
        let mut o = obs(&[]);
        o.robot.heading = f32::INFINITY;
        assert_eq!(Scene::<2>::from_observation(&o).unwrap_err(), Error::InvalidRobotState);
    }

    #[test]
    fn prediction_is_constant_velocity() {
        let h = Human::new(Vec2::new(1.0, 2.0), Vec2::new(0.5, -1.0));
        let p = h.predict(10);
        assert!((p - Vec2::new(1.5, 1.0)).norm() < 1e-6);
        assert_eq!(h.predict(0), h.pos);
    }

    /// The predicted speeds: each human's displacement over the first step, computed once per
    /// update; 0 for unused slots, for a standing human and with a single predicted step.
    #[test]
    fn prediction_speeds_are_the_first_steps_displacement() {
        let hs =
            [Human::new(Vec2::new(1.0, 2.0), Vec2::new(0.6, -0.8)), Human::new(Vec2::new(-3.0, 0.0), Vec2::zeros())];
        let scene = Scene::<4>::from_observation(&obs(&hs)).unwrap();
        let p = Prediction::<4, 5>::from_scene(&scene);
        assert!((p.speed(0) - 1.0).abs() < 1e-5, "{}", p.speed(0));
        assert_eq!((p.speed(1), p.speed(2), p.speed(3), p.speed(9)), (0.0, 0.0, 0.0, 0.0));
        let ((x0, y0), (x1, y1)) = (p.slots(0), p.slots(1));
        let want = crate::math::lanes::sqrt((x1[0] - x0[0]).powi(2) + (y1[0] - y0[0]).powi(2)) * (1.0 / DT);
        assert_eq!(p.speed(0).to_bits(), want.to_bits());
        assert_eq!(Prediction::<4, 1>::from_scene(&scene).speed(0), 0.0, "one step predicted: no speed");
        // An update with fewer humans clears the speeds of the slots it no longer uses.
        let mut q = p.clone();
        q.update(&Scene::<4>::from_observation(&obs(&hs[1..])).unwrap());
        assert_eq!(q.speed(0), 0.0);
    }
}
