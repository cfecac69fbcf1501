//! The simulated crowd of the evaluation protocol (reference.md §8): 20 humans driven by the
//! social-force model, reacting to each other and to the robot.
//!
//! World frame, metres, seconds, m/s. One step lasts [`SfmParams::dt`] (= [`DT`], 0.1 s).
//!
//! Per human `i`, at every step, from the state of everyone at the start of the step
//! (synchronous update):
//! - if `‖g_i − x_i‖ < stop_radius` the human stops (`v_i = 0`, `x_i` unchanged, for good);
//! - goal force `(v_des·ê − v_i)/τ`, `ê` the unit vector to its goal;
//! - repulsion from every other human and from the robot:
//!   `−∇_r A·exp(−b/B)`, `b = ½·√((‖r‖ + ‖r − w‖)² − ‖w‖²)`, `r = x_i − x_j`,
//!   `w = (v_i − v_j)·dt_b` (the reference code's sign, see [`BarrierVelocity`]), with the
//!   radicand floored at 10⁻⁶ as in the reference;
//! - `v_i += a·dt`, then capped at `max_speed_factor·v_des`; `x_i += v_i·dt`.
//!
//! The gradient of the repulsion is computed **analytically** (see [`repulsion`]); a unit test
//! checks it against a central difference.
//!
//! The robot enters the repulsion as one more agent at the state the runner passes to
//! [`Environment::step`], i.e. where the robot is *after* its own move of the same step, with
//! its world-frame velocity [`RobotState::vel`]. That is the reference's order too (the robot
//! moves first, then the humans react to its new position).
//!
//! Randomness: scenario `seed` draws the crowd from `Xoshiro128pp::from_u64(seed)` (for each
//! human in turn: start by rejection, goal by rejection, desired speed); the observation noise
//! of `sfm-noisy` comes from a separate stream, `Gaussian::new(seed ^ NOISE_STREAM)`, so the
//! true crowd of scenario `i` is the same with and without noise at t = 0.

use super::Environment;
use anyhow::{Result, bail, ensure};
use flowmppi_core::{
    DT, HORIZON, Human, RobotState, Vec2,
    rng::{Gaussian, Xoshiro128pp},
};

/// Mixed into the scenario seed to seed the observation-noise stream.
pub const NOISE_STREAM: u64 = 0x6E6F_6973_655F_7331;

/// The stream [`SfmParams::far`] draws the robot's goal from (`seed ^ FAR_GOAL_STREAM`).
pub const FAR_GOAL_STREAM: u64 = 0x6661_725F_676F_616C;

/// Most rejection-sampling tries per drawn point before giving up with an error.
const MAX_TRIES: usize = 100_000;

/// Which relative velocity enters the barrier's `w = v_rel·dt_b`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BarrierVelocity {
    /// `v_rel = v_i − v_j` (this human minus the other), the reference code's choice. Then
    /// `r − w` is the relative position one step in the *past*, so an approaching pair feels a
    /// weaker repulsion than a separating one.
    #[default]
    SelfMinusOther,
    /// `v_rel = v_j − v_i`: `r − w` is the relative position one step *ahead*, as in Helbing's
    /// elliptical potential (`r − v_β·Δt·e_β`); approaching pairs repel more. Not the reference.
    OtherMinusSelf,
}

/// Parameters of the social-force crowd. [`Default`] is the reference protocol (§8), with
/// no observation noise; [`SfmParams::noisy`] adds σ = 0.05 m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SfmParams {
    /// Number of humans (20).
    pub humans: usize,
    /// Robot start, m (0, 0); the robot starts at rest with heading 0.
    pub robot_start: Vec2,
    /// Robot goal, m (6, 6).
    pub robot_goal: Vec2,
    /// Episode length in steps (80).
    pub steps: usize,
    /// Lower corner of the square where starts and goals are drawn, m (−2 on both axes).
    pub area_lo: f32,
    /// Upper corner of that square, m (8 on both axes).
    pub area_hi: f32,
    /// A human's start is at least this far from the robot start, m (1.5).
    pub min_start_to_robot: f32,
    /// A human's goal is at least this far from the robot's goal, m (2.0).
    pub min_goal_to_robot_goal: f32,
    /// Desired speed drawn uniformly in `[speed_lo, speed_hi)`, m/s (0.8).
    pub speed_lo: f32,
    /// Upper bound of the desired speed, m/s (1.3).
    pub speed_hi: f32,
    /// Relaxation time τ of the goal force, s (0.5).
    pub tau: f64,
    /// Repulsion strength A, m²/s² (2.1).
    pub repulsion_a: f64,
    /// Repulsion range B, m (0.5).
    pub repulsion_b: f64,
    /// The time `dt_b` in the barrier's `w = v_rel·dt_b`, s (0.1).
    pub barrier_dt: f64,
    /// Sign convention of the barrier's relative velocity (reference: self minus other).
    pub barrier_velocity: BarrierVelocity,
    /// Integration step, s (0.1).
    pub dt: f64,
    /// Speed cap as a multiple of the desired speed (1.3).
    pub max_speed_factor: f64,
    /// A human stops for good once closer than this to its goal, m (0.1).
    pub stop_radius: f64,
    /// Whether the humans are repelled by the robot (true). False gives a crowd that ignores
    /// the robot (used to test the crowd on its own).
    pub react_to_robot: bool,
    /// Standard deviation of the Gaussian noise added to each observed position coordinate,
    /// m (0 for `sfm`, 0.05 for `sfm-noisy`). Velocities are observed exactly; the truth
    /// never sees the noise.
    pub obs_noise_sigma: f32,
}

impl Default for SfmParams {
    fn default() -> Self {
        Self {
            humans: 20,
            robot_start: Vec2::new(0.0, 0.0),
            robot_goal: Vec2::new(6.0, 6.0),
            steps: HORIZON,
            area_lo: -2.0,
            area_hi: 8.0,
            min_start_to_robot: 1.5,
            min_goal_to_robot_goal: 2.0,
            speed_lo: 0.8,
            speed_hi: 1.3,
            tau: 0.5,
            repulsion_a: 2.1,
            repulsion_b: 0.5,
            barrier_dt: DT as f64,
            barrier_velocity: BarrierVelocity::SelfMinusOther,
            dt: DT as f64,
            max_speed_factor: 1.3,
            stop_radius: 0.1,
            react_to_robot: true,
            obs_noise_sigma: 0.0,
        }
    }
}

impl SfmParams {
    /// The reference crowd observed with σ = 0.05 m position noise (`sfm-noisy`).
    pub fn noisy() -> Self {
        Self { obs_noise_sigma: 0.05, ..Self::default() }
    }

    /// A long episode for deployment checks (`sfm-far`): 400 steps (40 s), the robot's goal
    /// 10–20 m from its start at (0, 0) in a direction drawn per scenario within the first
    /// quadrant, in a square area from −2 m to 2 m past the goal's larger coordinate, with the
    /// reference crowd's density (0.2 humans per m², at most 80 humans).
    pub fn far(scenario: u64) -> Self {
        let mut rng = Xoshiro128pp::from_u64(scenario ^ FAR_GOAL_STREAM);
        let d = rng.uniform(10.0, 20.0);
        let a = rng.uniform(0.0, core::f32::consts::FRAC_PI_2);
        let goal = Vec2::new(d * a.cos(), d * a.sin());
        let hi = goal.x.max(goal.y) + 2.0;
        let side = hi + 2.0;
        let humans = ((0.2 * side * side).round() as usize).min(80);
        Self { humans, robot_goal: goal, steps: 400, area_lo: -2.0, area_hi: hi, ..Self::default() }
    }

    /// Checks that every value is finite and in range.
    ///
    /// # Errors
    /// A message naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let finite32 = [
            self.robot_start.x,
            self.robot_start.y,
            self.robot_goal.x,
            self.robot_goal.y,
            self.area_lo,
            self.area_hi,
            self.min_start_to_robot,
            self.min_goal_to_robot_goal,
            self.speed_lo,
            self.speed_hi,
            self.obs_noise_sigma,
        ];
        ensure!(finite32.iter().all(|x| x.is_finite()), "social-force parameters must be finite");
        let finite64 = [
            self.tau,
            self.repulsion_a,
            self.repulsion_b,
            self.barrier_dt,
            self.dt,
            self.max_speed_factor,
            self.stop_radius,
        ];
        ensure!(finite64.iter().all(|x| x.is_finite()), "social-force parameters must be finite");
        ensure!(self.area_lo < self.area_hi, "area_lo must be below area_hi");
        ensure!(0.0 < self.speed_lo && self.speed_lo <= self.speed_hi, "need 0 < speed_lo <= speed_hi");
        ensure!(self.tau > 0.0 && self.repulsion_b > 0.0 && self.dt > 0.0, "tau, B and dt must be positive");
        ensure!(self.repulsion_a >= 0.0 && self.barrier_dt >= 0.0, "A and dt_b must be non-negative");
        ensure!(self.max_speed_factor > 0.0 && self.stop_radius >= 0.0, "bad speed cap or stop radius");
        ensure!(self.obs_noise_sigma >= 0.0, "obs_noise_sigma must be non-negative");
        ensure!(self.min_start_to_robot >= 0.0 && self.min_goal_to_robot_goal >= 0.0, "bad exclusion radii");
        Ok(())
    }
}

/// One simulated human's private state (f64 for the integration).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Agent {
    pos: [f64; 2],
    vel: [f64; 2],
    goal: [f64; 2],
    desired_speed: f64,
    stopped: bool,
}

/// The social-force crowd of one scenario.
#[derive(Debug, Clone)]
pub struct SocialForceEnv {
    params: SfmParams,
    agents: Vec<Agent>,
    next: Vec<Agent>,
    truth: Vec<Human>,
    noise: Gaussian,
    time_step: usize,
}

impl SocialForceEnv {
    /// The crowd of scenario `seed`, at time 0 (all humans at rest at their starts).
    ///
    /// # Errors
    /// Invalid parameters, or rejection sampling that cannot find a start or goal (e.g. an
    /// exclusion radius covering the whole area).
    pub fn new(params: SfmParams, seed: u64) -> Result<Self> {
        params.validate()?;
        let mut rng = Xoshiro128pp::from_u64(seed);
        let mut agents = Vec::with_capacity(params.humans);
        for _ in 0..params.humans {
            let start = sample_away(&mut rng, &params, params.robot_start, params.min_start_to_robot)?;
            let goal = sample_away(&mut rng, &params, params.robot_goal, params.min_goal_to_robot_goal)?;
            let desired_speed = rng.uniform(params.speed_lo, params.speed_hi) as f64;
            agents.push(Agent {
                pos: [start.x as f64, start.y as f64],
                vel: [0.0; 2],
                goal: [goal.x as f64, goal.y as f64],
                desired_speed,
                stopped: false,
            });
        }
        let mut env = Self {
            params,
            next: agents.clone(),
            agents,
            truth: Vec::with_capacity(params.humans),
            noise: Gaussian::new(seed ^ NOISE_STREAM),
            time_step: 0,
        };
        env.refresh_truth();
        Ok(env)
    }

    /// A crowd placed by hand: each human `(start, goal, desired speed)` in m and m/s, at rest
    /// at its start at time 0. `params.humans` is ignored; the drawing parameters are unused.
    ///
    /// # Errors
    /// Invalid parameters, or a non-finite or negative entry.
    pub fn from_agents(params: SfmParams, humans: &[(Vec2, Vec2, f32)], seed: u64) -> Result<Self> {
        params.validate()?;
        let mut agents = Vec::with_capacity(humans.len());
        for &(start, goal, speed) in humans {
            let ok = [start.x, start.y, goal.x, goal.y, speed].iter().all(|x| x.is_finite()) && speed >= 0.0;
            ensure!(ok, "human start, goal and speed must be finite and the speed non-negative");
            agents.push(Agent {
                pos: [start.x as f64, start.y as f64],
                vel: [0.0; 2],
                goal: [goal.x as f64, goal.y as f64],
                desired_speed: speed as f64,
                stopped: false,
            });
        }
        let params = SfmParams { humans: agents.len(), ..params };
        let mut env = Self {
            params,
            next: agents.clone(),
            agents,
            truth: Vec::with_capacity(humans.len()),
            noise: Gaussian::new(seed ^ NOISE_STREAM),
            time_step: 0,
        };
        env.refresh_truth();
        Ok(env)
    }

    /// The parameters.
    pub fn params(&self) -> &SfmParams {
        &self.params
    }

    /// Each human's goal, m, in the order of [`Environment::humans`].
    pub fn human_goals(&self) -> Vec<Vec2> {
        self.agents.iter().map(|a| Vec2::new(a.goal[0] as f32, a.goal[1] as f32)).collect()
    }

    /// Each human's desired speed, m/s.
    pub fn desired_speeds(&self) -> Vec<f32> {
        self.agents.iter().map(|a| a.desired_speed as f32).collect()
    }

    /// Whether each human has stopped at its goal.
    pub fn stopped(&self) -> Vec<bool> {
        self.agents.iter().map(|a| a.stopped).collect()
    }

    /// Steps taken since time 0.
    pub fn time_step(&self) -> usize {
        self.time_step
    }

    fn refresh_truth(&mut self) {
        self.truth.clear();
        self.truth.extend(self.agents.iter().map(|a| {
            Human::new(Vec2::new(a.pos[0] as f32, a.pos[1] as f32), Vec2::new(a.vel[0] as f32, a.vel[1] as f32))
        }));
    }
}

/// A uniform point of the square at least `min_dist` from `centre` (rejection sampling).
fn sample_away(rng: &mut Xoshiro128pp, p: &SfmParams, centre: Vec2, min_dist: f32) -> Result<Vec2> {
    for _ in 0..MAX_TRIES {
        let x = rng.uniform(p.area_lo, p.area_hi);
        let y = rng.uniform(p.area_lo, p.area_hi);
        let q = Vec2::new(x, y);
        if (q - centre).norm() >= min_dist {
            return Ok(q);
        }
    }
    bail!("no point of the area is {min_dist} m from ({}, {}) after {MAX_TRIES} tries", centre.x, centre.y)
}

/// The repulsive acceleration on an agent, m/s²: `−∇_r A·exp(−b(r)/B)` with
/// `b = ½√((‖r‖ + ‖r − w‖)² − ‖w‖²)`, `r` the offset from the other agent to this one (m),
/// `w = v_rel·dt_b` (m), `v_rel` this agent's velocity minus the other's.
///
/// Analytic gradient: with `d = ‖r‖`, `q = ‖r − w‖`, `E = (d + q)² − ‖w‖²`,
/// `∇b = (d + q)(r/d + (r − w)/q) / (4b)`, so the force is `(A/B)·exp(−b/B)·∇b`. Where a norm
/// is zero its unit vector counts as zero; where `E` is below the reference's floor 10⁻⁶ the
/// floored `b` is constant and the force is zero (what the reference's autodiff gives).
pub fn repulsion(r: [f64; 2], w: [f64; 2], a: f64, b_range: f64) -> [f64; 2] {
    let d = r[0].hypot(r[1]);
    let rw = [r[0] - w[0], r[1] - w[1]];
    let q = rw[0].hypot(rw[1]);
    let e = (d + q) * (d + q) - (w[0] * w[0] + w[1] * w[1]);
    let b = 0.5 * e.max(1e-6).sqrt();
    if e <= 1e-6 || !b.is_finite() {
        return [0.0; 2];
    }
    let unit = |v: [f64; 2], n: f64| if n > 0.0 { [v[0] / n, v[1] / n] } else { [0.0; 2] };
    let (ur, uq) = (unit(r, d), unit(rw, q));
    let k = (a / b_range) * (-b / b_range).exp() * (d + q) / (4.0 * b);
    let f = [k * (ur[0] + uq[0]), k * (ur[1] + uq[1])];
    if f[0].is_finite() && f[1].is_finite() { f } else { [0.0; 2] }
}

/// The potential `A·exp(−b/B)` whose negative gradient [`repulsion`] returns (for tests).
pub fn repulsion_potential(r: [f64; 2], w: [f64; 2], a: f64, b_range: f64) -> f64 {
    let d = r[0].hypot(r[1]);
    let q = (r[0] - w[0]).hypot(r[1] - w[1]);
    let e = (d + q) * (d + q) - (w[0] * w[0] + w[1] * w[1]);
    a * (-(0.5 * e.max(1e-6).sqrt()) / b_range).exp()
}

impl Environment for SocialForceEnv {
    fn robot_start(&self) -> RobotState {
        RobotState::at_rest(self.params.robot_start, 0.0)
    }

    fn goal(&self) -> Vec2 {
        self.params.robot_goal
    }

    fn steps(&self) -> usize {
        self.params.steps
    }

    fn humans(&self) -> &[Human] {
        &self.truth
    }

    /// Positions plus N(0, σ²) per coordinate (σ = [`SfmParams::obs_noise_sigma`]), exact
    /// velocities. With σ = 0 no noise is drawn.
    fn observe(&mut self, out: &mut Vec<Human>) {
        out.clear();
        let sigma = self.params.obs_noise_sigma;
        for h in &self.truth {
            let mut o = *h;
            if sigma > 0.0 {
                o.pos.x += self.noise.normal(0.0, sigma);
                o.pos.y += self.noise.normal(0.0, sigma);
            }
            out.push(o);
        }
    }

    /// One synchronous social-force step. A non-finite robot state is ignored (the humans
    /// then do not see the robot this step) so that it cannot poison the crowd.
    fn step(&mut self, robot: &RobotState) {
        let p = self.params;
        let robot = (p.react_to_robot && robot.is_finite())
            .then(|| ([robot.pos.x as f64, robot.pos.y as f64], [robot.vel.x as f64, robot.vel.y as f64]));
        for (i, me) in self.agents.iter().enumerate() {
            let mut n = *me;
            let to_goal = [me.goal[0] - me.pos[0], me.goal[1] - me.pos[1]];
            let dist = to_goal[0].hypot(to_goal[1]);
            if me.stopped || dist < p.stop_radius {
                n.vel = [0.0; 2];
                n.stopped = true;
                self.next[i] = n;
                continue;
            }
            let mut acc = [
                (me.desired_speed * to_goal[0] / dist - me.vel[0]) / p.tau,
                (me.desired_speed * to_goal[1] / dist - me.vel[1]) / p.tau,
            ];
            let sign = match p.barrier_velocity {
                BarrierVelocity::SelfMinusOther => p.barrier_dt,
                BarrierVelocity::OtherMinusSelf => -p.barrier_dt,
            };
            let mut push = |pos: [f64; 2], vel: [f64; 2]| {
                let r = [me.pos[0] - pos[0], me.pos[1] - pos[1]];
                let w = [(me.vel[0] - vel[0]) * sign, (me.vel[1] - vel[1]) * sign];
                let f = repulsion(r, w, p.repulsion_a, p.repulsion_b);
                acc[0] += f[0];
                acc[1] += f[1];
            };
            for (j, other) in self.agents.iter().enumerate() {
                if j != i {
                    push(other.pos, other.vel);
                }
            }
            if let Some((rp, rv)) = robot {
                push(rp, rv);
            }
            let mut v = [me.vel[0] + acc[0] * p.dt, me.vel[1] + acc[1] * p.dt];
            let speed = v[0].hypot(v[1]);
            let cap = p.max_speed_factor * me.desired_speed;
            if speed > cap {
                v = [v[0] / speed * cap, v[1] / speed * cap];
            }
            n.vel = v;
            n.pos = [me.pos[0] + v[0] * p.dt, me.pos[1] + v[1] * p.dt];
            self.next[i] = n;
        }
        std::mem::swap(&mut self.agents, &mut self.next);
        self.time_step += 1;
        self.refresh_truth();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn far_episodes_have_far_goals_and_the_reference_density() {
        for i in 0..50 {
            let p = SfmParams::far(i);
            let d = p.robot_goal.norm();
            assert!((10.0..20.0).contains(&d) && p.robot_goal.x >= 0.0 && p.robot_goal.y >= 0.0, "{i}: {d}");
            assert_eq!(p.steps, 400);
            let side = p.area_hi - p.area_lo;
            assert!(p.robot_goal.x <= p.area_hi - 1.99 && p.robot_goal.y <= p.area_hi - 1.99);
            assert!((p.humans as f32 - 0.2 * side * side).abs() <= 1.0 || p.humans == 80, "{i}: {}", p.humans);
            assert_eq!(p, SfmParams::far(i), "deterministic");
            SocialForceEnv::new(p, i).unwrap();
        }
        assert_ne!(SfmParams::far(0).robot_goal, SfmParams::far(1).robot_goal);
    }

    #[test]
    fn analytic_gradient_matches_central_difference() {
        let (a, b) = (2.1, 0.5);
        let cases = [
            ([0.7, 0.2], [0.05, -0.1]),
            ([-0.3, 1.1], [0.0, 0.0]),
            ([1.5, -0.4], [0.2, 0.13]),
            ([0.25, 0.25], [-0.1, -0.1]),
        ];
        for (r, w) in cases {
            let f = repulsion(r, w, a, b);
            let h = 1e-6;
            for k in 0..2 {
                let mut rp = r;
                let mut rm = r;
                rp[k] += h;
                rm[k] -= h;
                let g = (repulsion_potential(rp, w, a, b) - repulsion_potential(rm, w, a, b)) / (2.0 * h);
                assert!((f[k] + g).abs() < 1e-6 * (1.0 + g.abs()), "r={r:?} w={w:?} k={k}: {} vs {}", f[k], -g);
            }
        }
    }

    #[test]
    fn repulsion_pushes_apart_and_decays() {
        let near = repulsion([0.5, 0.0], [0.0, 0.0], 2.1, 0.5);
        let far = repulsion([2.0, 0.0], [0.0, 0.0], 2.1, 0.5);
        assert!(near[0] > 0.0 && near[1].abs() < 1e-12);
        assert!(far[0] > 0.0 && far[0] < near[0] * 0.1);
        // Coincident agents: no direction, no force, no NaN.
        assert_eq!(repulsion([0.0, 0.0], [0.0, 0.0], 2.1, 0.5), [0.0, 0.0]);
    }

    #[test]
    fn draws_respect_the_protocol() {
        for seed in 0..50 {
            let env = SocialForceEnv::new(SfmParams::default(), seed).unwrap();
            assert_eq!(env.humans().len(), 20);
            for (h, (g, s)) in env.humans().iter().zip(env.human_goals().iter().zip(env.desired_speeds())) {
                assert!(h.pos.norm() >= 1.5);
                assert!((g - Vec2::new(6.0, 6.0)).norm() >= 2.0);
                for c in [h.pos.x, h.pos.y, g.x, g.y] {
                    assert!((-2.0..8.0).contains(&c));
                }
                assert!((0.8..1.3).contains(&s));
                assert_eq!(h.vel, Vec2::zeros());
            }
        }
    }

    #[test]
    fn same_seed_same_crowd_other_seed_other_crowd() {
        let run = |seed| {
            let mut e = SocialForceEnv::new(SfmParams::default(), seed).unwrap();
            let robot = RobotState::AT_REST_ORIGIN;
            for _ in 0..30 {
                e.step(&robot);
            }
            e.humans().to_vec()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
    }

    #[test]
    fn noise_touches_observations_only() {
        let mut clean = SocialForceEnv::new(SfmParams::default(), 3).unwrap();
        let mut noisy = SocialForceEnv::new(SfmParams::noisy(), 3).unwrap();
        let (mut oc, mut on) = (Vec::new(), Vec::new());
        let mut sq = 0.0f64;
        let mut n = 0usize;
        for _ in 0..40 {
            clean.observe(&mut oc);
            noisy.observe(&mut on);
            assert_eq!(oc, clean.humans());
            for (a, b) in on.iter().zip(noisy.humans()) {
                assert_eq!(a.vel, b.vel);
                let d = a.pos - b.pos;
                sq += (d.x as f64).powi(2) + (d.y as f64).powi(2);
                n += 2;
            }
            let robot = RobotState::at_rest(Vec2::new(-50.0, -50.0), 0.0);
            clean.step(&robot);
            noisy.step(&robot);
            assert_eq!(clean.humans(), noisy.humans());
        }
        let sigma = (sq / n as f64).sqrt();
        assert!((sigma - 0.05).abs() < 0.005, "empirical sigma {sigma}");
    }

    #[test]
    fn humans_react_to_the_robot() {
        let p = SfmParams { humans: 1, ..SfmParams::default() };
        let mut with = SocialForceEnv::new(p, 1).unwrap();
        let mut without = SocialForceEnv::new(SfmParams { react_to_robot: false, ..p }, 1).unwrap();
        assert_eq!(with.humans(), without.humans());
        let h = with.humans()[0].pos;
        let robot = RobotState::at_rest(h + Vec2::new(0.4, 0.0), 0.0);
        with.step(&robot);
        without.step(&robot);
        // Pushed away from the robot (−x side) relative to the robot-blind crowd.
        assert!(with.humans()[0].pos.x < without.humans()[0].pos.x - 1e-4);
    }

    #[test]
    fn bad_params_are_errors_not_panics() {
        let p = SfmParams { min_start_to_robot: 100.0, ..SfmParams::default() };
        assert!(SocialForceEnv::new(p, 0).is_err());
        let p = SfmParams { tau: f64::NAN, ..SfmParams::default() };
        assert!(SocialForceEnv::new(p, 0).is_err());
        let p = SfmParams { area_lo: 3.0, area_hi: 3.0, ..SfmParams::default() };
        assert!(SocialForceEnv::new(p, 0).is_err());
    }
}
