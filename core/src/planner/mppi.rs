//! "mppi": the paper's baseline, Gaussian MPPI around the previous shifted solution.

use super::{Plan, Planner, shift_sequence};
use crate::{
    ConfigError, Error, Observation, Robot, RobotKind, Scene, Vec2,
    refine::cost::CostParams,
    refine::mppi::{HorizonMode, Mppi, MppiParams},
    rng::{Gaussian, NormalMethod},
    scene::Prediction,
};

/// Configuration of [`MppiPlanner`]. [`MppiPlannerConfig::reference`] gives the paper's
/// baseline: 2,000 samples (the rollout budget of CFM-MPPI*, 10 modes × 200), λ = 0.1,
/// σ per robot model, one iteration, shrinking horizon over an 80-step episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MppiPlannerConfig {
    /// MPPI sampling parameters.
    pub mppi: MppiParams,
    /// Costs.
    pub cost: CostParams,
    /// Horizon rule.
    pub horizon: HorizonMode,
    /// How the rollouts' Gaussian perturbations are drawn ([`NormalMethod::Polar`] in the
    /// reference and every shipped configuration).
    pub normals: NormalMethod,
}

impl MppiPlannerConfig {
    /// The reference baseline for `kind`.
    pub fn reference(kind: RobotKind) -> Self {
        Self {
            mppi: MppiParams { samples: 2000, sigma: MppiParams::sigma_for(kind), ..MppiParams::default() },
            cost: CostParams::default(),
            horizon: HorizonMode::Shrinking { episode_steps: crate::HORIZON },
            normals: NormalMethod::Polar,
        }
    }

    /// The tuned default for `kind` (`configs/default.toml`): the reference with the
    /// proximity penalty capped at 10⁴ instead of flat inside the radius, and for the double
    /// integrator a 0.6 m penalty radius ([`CostParams::tuned_for`]).
    pub fn tuned(kind: RobotKind) -> Self {
        Self { cost: CostParams::tuned_for(kind), ..Self::reference(kind) }
    }

    /// Checks every field (MPPI, costs, horizon).
    ///
    /// # Errors
    /// The first field out of range; an MPPI field's [`ConfigError::field`] is relative to
    /// the `mppi` section.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.mppi.validate()?;
        self.cost.validate()?;
        self.horizon.validate()
    }
}

/// Gaussian MPPI planner for up to `N` humans and horizons up to `H` steps.
///
/// State between calls: the previous solution (shifted by one step before each update) and
/// the episode step. The smoothness cost's `u_{−1}` is zero, as in the reference.
#[derive(Debug, Clone)]
pub struct MppiPlanner<const N: usize, const H: usize> {
    robot: Robot,
    config: MppiPlannerConfig,
    scene: Scene<N>,
    pred: Prediction<N, H>,
    mppi: Mppi<H>,
    rng: Gaussian,
    solution: [Vec2; H],
    len: usize,
    step: usize,
}

impl<const N: usize, const H: usize> MppiPlanner<N, H> {
    /// A planner for `robot` seeded with `seed`.
    pub fn new(robot: Robot, config: MppiPlannerConfig, seed: u64) -> Self {
        const { assert!(H > 0, "MppiPlanner needs a horizon H of at least 1") };
        Self {
            robot,
            config,
            scene: Scene::empty(),
            pred: Prediction::new(),
            mppi: Mppi::new(),
            rng: Gaussian::with_method(seed, config.normals),
            solution: [Vec2::new(0.0, 0.0); H],
            len: 0,
            step: 0,
        }
    }

    /// The scene of the last call.
    pub fn scene(&self) -> &Scene<N> {
        &self.scene
    }
}

impl<const N: usize, const H: usize> Planner for MppiPlanner<N, H> {
    fn plan(&mut self, obs: &Observation<'_>) -> Result<Plan<'_>, Error> {
        // Every call is one control period, also a failed one: time moves on either way.
        let h = self.config.horizon.horizon(self.step, H);
        self.step += 1;
        if self.len > 0 {
            shift_sequence(&mut self.solution, self.len);
            let last = self.solution[self.len - 1];
            for u in self.solution[self.len.min(h)..h].iter_mut() {
                *u = last;
            }
        } else {
            for u in self.solution[..h].iter_mut() {
                *u = Vec2::zeros();
            }
        }
        self.len = h;
        self.scene.update(obs)?;
        self.pred.update(&self.scene);
        let seq = &mut self.solution[..h];
        self.mppi.optimize(
            &self.robot,
            &self.pred,
            &self.config.cost,
            &self.config.mppi,
            &mut self.rng,
            Vec2::zeros(),
            seq,
        )?;
        let cost = self.config.cost.rollout_cost(&self.robot, &self.pred, seq, Vec2::zeros());
        Ok(Plan { control: seq[0], sequence: seq, cost })
    }

    fn reset(&mut self, seed: u64) {
        self.rng.reseed(seed);
        self.len = 0;
        self.step = 0;
        self.scene = Scene::empty();
    }

    fn name(&self) -> &'static str {
        "mppi"
    }
}
