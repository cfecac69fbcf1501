//! The keys of a planner configuration file and how each lands on the core's configuration.
//!
//! Every section and every key is optional: a file (or a `--set`) states what differs from the
//! values below it. Unknown keys are errors (serde's `deny_unknown_fields`), so a typo is named
//! with its line instead of silently ignored.

use flowmppi_core::{
    ConfigError, Vec2,
    guidance::reward::TOP_K,
    guidance::sampler::{DdimConfig, Generator, GradRescale, MAX_BLOCKS, MAX_SCHEDULE, RewardOn, SamplerConfig},
    planner::{FrameAxis, WarmSource},
    refine::cost::CostParams,
    refine::mppi::{HorizonMode, MppiParams},
    rng::NormalMethod,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One layer of settings: the file's top level, a `[robot.<kind>]` table, a
/// `[planner.<name>]` table or a `[planner.<name>.robot.<kind>]` table.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Layer {
    /// The built-in configuration this file's keys go over (top level of a file only):
    /// `"reference"` (what a file without it does) or `"default"` (the built-in default).
    pub extends: Option<ExtendsKey>,
    /// The planners' sizes: `"paper"` (200 guided samples, K* ≤ 10, 32 humans) or `"mcu"`
    /// (the microcontroller's: 40 guided samples, K* ≤ 4, the 16 nearest humans, the int8
    /// model by default).
    pub size: Option<SizeKey>,
    /// Model-frame axis of the CFM planners: `"heading"` or `"world"`.
    pub frame: Option<FrameKey>,
    /// How every planner draws its Gaussian numbers: `"polar"` (the reference, and every
    /// shipped configuration) or `"ziggurat"` (cheaper; a different stream, so different
    /// results from the same seed).
    pub normals: Option<NormalsKey>,
    /// The horizon rule.
    pub horizon: Option<HorizonKeys>,
    /// The CFM planners' warm start.
    pub warm: Option<WarmKeys>,
    /// Guided sampling (reference §3).
    pub sampler: Option<SamplerKeys>,
    /// The guidance rewards (CBF safety and goal).
    pub guidance: Option<GuidanceKeys>,
    /// The CFM planners' MPPI: per-mode refinement of "cfm-mppi-star", λ of "cfm-mppi".
    pub refine: Option<RefineKeys>,
    /// The plain "mppi" planner.
    pub mppi: Option<MppiKeys>,
    /// MPPI costs and the mode-selection score (every planner).
    pub cost: Option<CostKeys>,
    /// The last-resort safety filter after the planner (every planner; off in the reference).
    pub safety: Option<SafetyKeys>,
    /// The goal hold after the planner (every planner; off in the reference).
    pub goal_hold: Option<GoalHoldKeys>,
    /// The CFM planners' anytime budget per step (off in the reference).
    pub anytime: Option<AnytimeKeys>,
    /// The robot's own limits, for the planners' rollouts and the simulated robot alike: at the
    /// top level or in `[robot.double-integrator]`, and read by the double integrator only
    /// (the unicycle's speed is its control limit).
    pub dynamics: Option<DynamicsKeys>,
    /// Per-robot layers: `unicycle`, `double-integrator`, `single-integrator`.
    pub robot: Option<BTreeMap<String, Layer>>,
    /// Per-planner layers: `mppi`, `cfm`, `cfm-mppi`, `cfm-mppi-star`.
    pub planner: Option<BTreeMap<String, Layer>>,
}

/// `extends = "reference" | "default"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExtendsKey {
    /// The reference values (as if `extends` were left out).
    Reference,
    /// The built-in default, `configs/default.toml`.
    Default,
}

/// `size = "paper" | "mcu"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SizeKey {
    /// The paper configuration: 200 guided samples, K* ≤ 10, 32 humans; MPPI with 32 humans.
    #[default]
    Paper,
    /// The microcontroller configuration (`flowmppi_core::planner::{CfmMcu, MppiMcu}`, as the
    /// firmware builds them): 40 guided samples, K* ≤ 4, the 16 nearest humans, the shipped
    /// int8 model unless `--model` says otherwise.
    Mcu,
}

/// `frame = "heading" | "world"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrameKey {
    /// +x along the robot's heading (direction of motion, or the goal when at rest).
    Heading,
    /// World axes, positions only translated (the reference code).
    World,
}

/// `normals = "polar" | "ziggurat"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum NormalsKey {
    /// Marsaglia's polar method (`flowmppi_core::rng::NormalMethod::Polar`).
    Polar,
    /// The 128-layer ziggurat (`flowmppi_core::rng::NormalMethod::Ziggurat`).
    Ziggurat,
}

impl From<NormalsKey> for NormalMethod {
    fn from(k: NormalsKey) -> Self {
        match k {
            NormalsKey::Polar => NormalMethod::Polar,
            NormalsKey::Ziggurat => NormalMethod::Ziggurat,
        }
    }
}

/// `[horizon]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HorizonKeys {
    /// `"shrinking"` (the paper's protocol: every plan ends at the episode's end) or
    /// `"receding"` (the planner's full capacity at every step).
    pub mode: Option<HorizonModeKey>,
    /// Episode length of the shrinking horizon, steps (80).
    pub episode_steps: Option<usize>,
}

/// `horizon.mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum HorizonModeKey {
    /// Plan `episode_steps − t` steps at episode step `t`.
    Shrinking,
    /// Plan the full capacity every step.
    Receding,
}

/// `[warm]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct WarmKeys {
    /// `"cfm"` (the winning CFM sample before refinement, the reference code), `"refined"`
    /// (the refined plan, the paper's text) or `"none"` (sample cold at every step).
    pub source: Option<WarmSourceKey>,
    /// Flow time the warm start begins at; the warm schedule becomes this time followed by
    /// the cold schedule's later times. Not together with `sampler.warm_schedule`.
    pub tau: Option<f32>,
    /// Sample cold at a step where the previous plan comes closer than this to a human's
    /// constant-velocity prediction, m (0, the reference: never).
    pub restart_clearance_m: Option<f32>,
    /// Steps of the previous plan that check looks at (20).
    pub restart_steps: Option<usize>,
}

/// `warm.source`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum WarmSourceKey {
    /// The winning CFM sample before refinement.
    Cfm,
    /// The refined plan, as single-integrator velocities.
    Refined,
    /// No warm start.
    None,
}

/// `[sampler]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SamplerKeys {
    /// Cold-start flow times, increasing from 0 to 1 (at most 16).
    pub cold_schedule: Option<Vec<f32>>,
    /// Warm-start flow times, increasing from τ₀ to 1 (at most 16).
    pub warm_schedule: Option<Vec<f32>>,
    /// Safety weight of each block of samples (at most 8 blocks).
    pub w_safe: Option<Vec<f32>>,
    /// Factor on every `w_safe` (1); for sweeps.
    pub w_safe_scale: Option<f32>,
    /// Weight of the goal gradient (0.1).
    pub goal_weight: Option<f32>,
    /// Base μ of the CBF markup `μ^(L−1−t)` (1.01).
    pub markup: Option<f32>,
    /// Gradient scaling: `"batch-norm"` (the reference) or `"raw"`.
    pub rescale: Option<RescaleKey>,
    /// Most executed velocities inpainted at the start of each sequence (10, at most 16).
    pub history: Option<usize>,
    /// Average speed, m/s, at which the samples are asked to reach the goal before holding
    /// still; 0 (the reference) asks them to arrive at the horizon's end.
    pub arrival_speed: Option<f32>,
    /// `"flow"` (integrate a flow-matching field over the schedules above; the CFM planners)
    /// or `"ddim"` (denoise an x0-predicting diffusion model; the Diff-MPPI planners, whose
    /// reference this is).
    pub generator: Option<GeneratorKey>,
    /// DDIM steps from pure noise to data, η = 0 (50; at most 1000).
    pub ddim_steps: Option<usize>,
    /// How many of the last DDIM steps are guided (10).
    pub ddim_guided_steps: Option<usize>,
    /// Where DDIM evaluates the rewards: `"noisy"` (the intermediate sequence, the
    /// reference's diffusion baseline) or `"predicted"` (the network's clean estimate).
    pub ddim_reward: Option<RewardOnKey>,
    /// Where the flow evaluates the rewards: `"predicted"` (the one-jump end point ẑ1, the
    /// reference) or `"noisy"` (the current sequence z).
    pub flow_reward: Option<RewardOnKey>,
    /// How many of the last flow steps are guided; absent (the reference), every step, as
    /// is 15 or more (a schedule has at most 15 steps; so `--set sampler.flow_guided_steps=15`
    /// undoes a file's value).
    pub flow_guided_steps: Option<usize>,
}

/// `sampler.generator`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GeneratorKey {
    /// Flow matching, Euler steps.
    Flow,
    /// DDIM over a diffusion model.
    Ddim,
}

/// `sampler.ddim_reward` and `sampler.flow_reward`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RewardOnKey {
    /// On the current sequence (the flow's z, DDIM's x_t).
    Noisy,
    /// On the network's clean prediction (the flow's ẑ1, DDIM's x̂0).
    Predicted,
}

impl From<RewardOnKey> for RewardOn {
    fn from(k: RewardOnKey) -> Self {
        match k {
            RewardOnKey::Noisy => RewardOn::Noisy,
            RewardOnKey::Predicted => RewardOn::Predicted,
        }
    }
}

impl From<RewardOn> for RewardOnKey {
    fn from(r: RewardOn) -> Self {
        match r {
            RewardOn::Noisy => RewardOnKey::Noisy,
            RewardOn::Predicted => RewardOnKey::Predicted,
        }
    }
}

/// `sampler.rescale`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum RescaleKey {
    /// `ĝ = g·‖v‖/(‖g‖ + 1e-8)`, norms over the batch.
    BatchNorm,
    /// Raw gradients.
    Raw,
}

/// `[guidance]` (the reward parameters; the step length is the protocol's 0.1 s).
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GuidanceKeys {
    /// Divisor from metres to model units (10).
    pub scale: Option<f32>,
    /// CBF safety radius, metres (0.5).
    pub radius_m: Option<f32>,
    /// CBF class-K gain α, 1/s (1).
    pub alpha: Option<f32>,
    /// Weights of the 5 most violated humans per step, worst first ([5, 4, 3, 2, 1]).
    pub top_weights: Option<[f32; TOP_K]>,
}

/// `[refine]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RefineKeys {
    /// Perturbed rollouts per mode (200).
    pub samples: Option<usize>,
    /// Softmax temperature λ (0.1).
    pub lambda: Option<f32>,
    /// Perturbation σ per control component, robot units ((0.3, 0.6) unicycle, (0.4, 0.4)
    /// double integrator).
    pub sigma: Option<[f32; 2]>,
    /// MPPI updates per mode (1).
    pub iterations: Option<usize>,
    /// K*, modes refined (10; at most the planner's capacity, 10 on the host).
    pub modes: Option<usize>,
    /// Least separation of the refined modes, metres, at their key point; 0 (the
    /// reference) refines the K* lowest scores.
    pub diversity_m: Option<f32>,
    /// The key point: where a candidate's sample is after this many steps (20).
    pub diversity_steps: Option<usize>,
    /// The previous step's plan, shifted one step, replaces the last guided candidate
    /// (false in the reference).
    pub keep_previous_plan: Option<bool>,
    /// A braking plan (stop as hard as the limits allow, then stand) replaces a guided
    /// candidate at every step (false in the reference).
    pub keep_braking_plan: Option<bool>,
    /// A goal plan (the tracked point straight to the goal at this speed, m/s, then still)
    /// replaces a guided candidate at every step; 0 (the reference) keeps none.
    pub goal_plan_speed: Option<f32>,
}

/// `[mppi]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MppiKeys {
    /// Perturbed rollouts per step (2000).
    pub samples: Option<usize>,
    /// Softmax temperature λ (0.1).
    pub lambda: Option<f32>,
    /// Perturbation σ per control component, robot units.
    pub sigma: Option<[f32; 2]>,
    /// MPPI updates per step (1).
    pub iterations: Option<usize>,
}

/// `[cost]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CostKeys {
    /// Weight of the distance to the goal at every step, 1/m (0.1).
    pub goal_weight: Option<f32>,
    /// Weight of the proximity penalty (100).
    pub proximity_weight: Option<f32>,
    /// Per-step decay γ of the proximity weight's extra term `1 + γ^t` (0.99).
    pub proximity_decay: Option<f32>,
    /// Steepness β of the proximity penalty, 1/m (20).
    pub beta: Option<f32>,
    /// Radius where the proximity penalty saturates, metres (0.5).
    pub radius_m: Option<f32>,
    /// Weight of the control-smoothness term (0.1).
    pub smooth_weight: Option<f32>,
    /// Weight of the terminal distance to the goal, 1/m (0.1).
    pub terminal_weight: Option<f32>,
    /// Weight of the squared distance to the previous optimum in the selection score (0.1).
    pub selection_weight: Option<f32>,
    /// Largest value of one human's proximity term: 1 (the reference) makes it flat inside
    /// the radius; above 1 it keeps growing inside, up to the cap.
    pub proximity_cap: Option<f32>,
    /// Weight of the robot's speed above `speed_limit_mps` at every step, 1/(m/s): 0 (the
    /// reference) leaves the term out.
    pub speed_weight: Option<f32>,
    /// Speed above which `speed_weight` applies, m/s, world frame (2).
    pub speed_limit_mps: Option<f32>,
    /// The speed term applies only at steps where a human is predicted within this distance
    /// of the robot centre, metres (inf: every step).
    pub speed_zone_m: Option<f32>,
    /// Measure the robot's velocity component towards the humans in the zone instead of its
    /// speed: only driving at people costs (false).
    pub speed_towards_humans: Option<bool>,
    /// Gain k of the prediction margin: human i at look-ahead τ (s) counts with radius
    /// `radius_m + min(prediction_margin_max_m, k·s_i·τ)`, s_i its predicted speed (m/s).
    /// Dimensionless; 0 (the reference) leaves the margin out.
    pub prediction_margin_gain: Option<f32>,
    /// Largest prediction margin, metres (0.3).
    pub prediction_margin_max_m: Option<f32>,
    /// Predicted speed (m/s) a human must exceed before the margin applies; the margin then
    /// grows with the excess, `k·max(0, s_i − s_0)·τ` (0: every moving human).
    pub prediction_margin_min_speed_mps: Option<f32>,
}

/// `[safety]`: the last-resort safety filter ([`flowmppi_core::safety`]).
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SafetyKeys {
    /// Run the filter after the planner (false).
    pub enabled: Option<bool>,
    /// Distance to keep from every predicted human centre, metres (0.55).
    pub radius_m: Option<f32>,
    /// Look-ahead of the check, steps of 0.1 s (10).
    pub lookahead_steps: Option<usize>,
    /// Steps an escape control is held before braking (5).
    pub hold_steps: Option<usize>,
}

/// `[goal_hold]`: braking and standing at the goal once arrived ([`flowmppi_core::goal_hold`]).
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GoalHoldKeys {
    /// The robot holds when braking brings its centre to rest within this distance of the
    /// goal, metres (0: never, the reference).
    pub radius_m: Option<f32>,
    /// Distance the braking and standing robot must keep from every predicted human centre,
    /// metres (0.6).
    pub clearance_m: Option<f32>,
    /// Look-ahead of the rest point and the clearance, steps of 0.1 s (20).
    pub lookahead_steps: Option<usize>,
}

/// `[robot.double-integrator.dynamics]` (or `[dynamics]`): the double integrator's limits beyond its controls'.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsKeys {
    /// Largest speed, m/s, world frame (inf, the reference: none). The reference's double
    /// integrator limits only its acceleration (±2 m/s² per axis), so on long walks it
    /// speeds up to 4–5 m/s; a real robot has a top speed. A faster step ends at this speed
    /// in the same direction (`flowmppi_core::DoubleIntegrator::max_speed`), in the planners'
    /// rollouts and in the simulated robot.
    pub max_speed_mps: Option<f32>,
}

/// `[anytime]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AnytimeKeys {
    /// Wall-clock budget of one planning step on the host, milliseconds (0: none). Before a
    /// piece of work that would not fit, the CFM planners skip the rest of the flow schedule,
    /// then further refinement modes (`flowmppi_core::budget`; `crate::anytime` says how the
    /// pieces are predicted); plain MPPI ignores it. Not deterministic: which steps are cut
    /// depends on the machine.
    pub budget_ms: Option<f64>,
    /// Safety factor on every predicted duration, `(1 + margin)·estimate`, ≥ 0 (0.25).
    pub margin: Option<f64>,
    /// Share of the difference by which a shorter measurement pulls its estimate down, in
    /// (0, 1] (0.05).
    pub release: Option<f64>,
}

/// Every setting of every planner, resolved for one robot and planner.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Planner sizes.
    pub size: SizeKey,
    /// Model-frame axis.
    pub frame: FrameAxis,
    /// How the planners draw Gaussian numbers.
    pub normals: NormalMethod,
    /// Horizon rule.
    pub horizon: HorizonMode,
    /// Warm-start source (`None`: cold every step).
    pub warm: Option<WarmSource>,
    /// Guided sampling.
    pub sampler: SamplerConfig,
    /// The CFM planners' MPPI.
    pub refine: MppiParams,
    /// K*.
    pub modes: usize,
    /// The samples' arrival speed, m/s (0: at the horizon's end).
    pub arrival_speed: f32,
    /// Least separation of the refined modes, m (0: the K* lowest scores).
    pub diversity_m: f32,
    /// Steps to the modes' key point.
    pub diversity_steps: usize,
    /// The warm start's restart clearance, m (0: never restart).
    pub restart_clearance_m: f32,
    /// Steps of the previous plan the restart checks.
    pub restart_steps: usize,
    /// The previous plan kept as a candidate.
    pub keep_previous_plan: bool,
    /// The braking plan kept as a candidate.
    pub keep_braking_plan: bool,
    /// The goal plan's speed, m/s (0: no goal plan).
    pub goal_plan_speed: f32,
    /// The double integrator's largest speed, m/s (inf: none).
    pub max_speed_mps: f32,
    /// The plain MPPI planner.
    pub mppi: MppiParams,
    /// Costs.
    pub cost: CostParams,
    /// The safety filter.
    pub safety: flowmppi_core::safety::SafetyConfig,
    /// The goal hold.
    pub goal_hold: flowmppi_core::goal_hold::GoalHoldConfig,
    /// The wall-clock anytime budget per step (`budget_ms = 0`: none).
    pub anytime: crate::anytime::AnytimeParams,
    /// `sampler.w_safe_scale` in force (applied by [`Settings::finish`]).
    pub w_safe_scale: f32,
    /// `warm.tau` in force, unless a later layer gave a warm schedule (applied by
    /// [`Settings::finish`]).
    pub warm_tau: Option<f32>,
    /// The DDIM settings in force (`sampler.ddim_*`), used when `sampler.generator` is DDIM
    /// (applied by [`Settings::finish`]).
    pub ddim: DdimConfig,
}

impl Settings {
    /// Applies the factors that depend on the final values: `w_safe × w_safe_scale`, and the
    /// warm schedule built from `warm.tau` and the final cold schedule; under DDIM, the flow's
    /// reward keys back at the reference; 15 or more flow guided steps as absent.
    ///
    /// # Errors
    /// A warm schedule that would not fit.
    pub fn finish(mut self) -> Result<Self, KeyError> {
        for w in self.sampler.w_safe.iter_mut() {
            *w *= self.w_safe_scale;
        }
        self.w_safe_scale = 1.0;
        if let Generator::Ddim(_) = self.sampler.generator {
            self.sampler.generator = Generator::Ddim(self.ddim);
            // DDIM has its own reward point and guided steps; the flow's are unused, and kept
            // at the reference so that equal DDIM planners compare equal.
            let reference = SamplerConfig::default();
            self.sampler.flow_reward = reference.flow_reward;
            self.sampler.flow_guided_steps = reference.flow_guided_steps;
        }
        // A schedule has at most MAX_SCHEDULE − 1 steps: that many guided steps or more is
        // every step, written as the reference writes it (absent).
        if self.sampler.flow_guided_steps.is_some_and(|k| k >= MAX_SCHEDULE - 1) {
            self.sampler.flow_guided_steps = None;
        }
        if let Some(tau) = self.warm_tau.take() {
            let mut sched = heapless::Vec::new();
            let later = self.sampler.cold_schedule.iter().copied().filter(|&t| t > tau);
            for t in std::iter::once(tau).chain(later) {
                sched.push(t).map_err(|_| KeyError::new("warm.tau", "the warm schedule would exceed 16 times"))?;
            }
            self.sampler.warm_schedule = sched;
        }
        Ok(self)
    }
}

/// A key whose value breaks its invariant, with the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyError {
    /// The key's path (`sampler.cold_schedule`).
    pub key: String,
    /// What is wrong.
    pub reason: String,
}

impl std::fmt::Display for KeyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.reason)
    }
}

impl KeyError {
    fn new(key: &str, reason: impl Into<String>) -> Self {
        Self { key: key.to_owned(), reason: reason.into() }
    }

    /// The core's verdict on a field, under the section it was read from.
    pub fn from_core(e: ConfigError, mppi_section: &str) -> Self {
        let field = e.field();
        let key = if matches!(
            e,
            ConfigError::MppiSamples | ConfigError::MppiLambda | ConfigError::MppiSigma | ConfigError::MppiIterations
        ) {
            format!("{mppi_section}.{field}")
        } else {
            field.to_owned()
        };
        Self { key, reason: e.invariant().to_owned() }
    }
}

fn bounded<const C: usize>(key: &str, xs: &[f32]) -> Result<heapless::Vec<f32, C>, KeyError> {
    heapless::Vec::from_slice(xs).map_err(|_| KeyError::new(key, format!("at most {C} values, got {}", xs.len())))
}

fn set<T: Copy>(dst: &mut T, v: Option<T>) {
    if let Some(v) = v {
        *dst = v;
    }
}

fn vec2(a: [f32; 2]) -> Vec2 {
    Vec2::new(a[0], a[1])
}

impl Layer {
    /// Writes this layer's keys over `s` (the robot and planner tables are not read here).
    /// `sampler.w_safe_scale` and `warm.tau` are remembered and applied by
    /// [`Settings::finish`], so a higher layer replaces them instead of compounding; a layer
    /// that gives `sampler.warm_schedule` cancels a `warm.tau` from below.
    ///
    /// # Errors
    /// A list longer than its capacity, a non-finite `w_safe_scale`, a `warm.tau` outside
    /// [0, 1), or `warm.tau` together with `sampler.warm_schedule` in the same layer.
    pub fn apply(&self, s: &mut Settings) -> Result<(), KeyError> {
        set(&mut s.size, self.size);
        if let Some(n) = self.normals {
            s.normals = n.into();
        }
        if let Some(f) = self.frame {
            s.frame = match f {
                FrameKey::Heading => FrameAxis::Heading,
                FrameKey::World => FrameAxis::World,
            };
        }
        if let Some(h) = &self.horizon {
            let steps = match (h.episode_steps, s.horizon) {
                (Some(n), _) => n,
                (None, HorizonMode::Shrinking { episode_steps }) => episode_steps,
                (None, HorizonMode::Receding) => flowmppi_core::HORIZON,
            };
            s.horizon = match (h.mode, s.horizon) {
                (Some(HorizonModeKey::Receding), _) | (None, HorizonMode::Receding) => HorizonMode::Receding,
                _ => HorizonMode::Shrinking { episode_steps: steps },
            };
        }
        if let Some(sm) = &self.sampler {
            let c = &mut s.sampler;
            if let Some(v) = &sm.cold_schedule {
                c.cold_schedule = bounded::<MAX_SCHEDULE>("sampler.cold_schedule", v)?;
            }
            if let Some(v) = &sm.warm_schedule {
                c.warm_schedule = bounded::<MAX_SCHEDULE>("sampler.warm_schedule", v)?;
                s.warm_tau = None;
            }
            if let Some(v) = &sm.w_safe {
                c.w_safe = bounded::<MAX_BLOCKS>("sampler.w_safe", v)?;
            }
            if let Some(k) = sm.w_safe_scale {
                if !k.is_finite() {
                    return Err(KeyError::new("sampler.w_safe_scale", "must be finite"));
                }
                s.w_safe_scale = k;
            }
            set(&mut c.goal_weight, sm.goal_weight);
            set(&mut c.markup, sm.markup);
            set(&mut c.history, sm.history);
            set(&mut s.arrival_speed, sm.arrival_speed);
            set(&mut s.ddim.steps, sm.ddim_steps);
            set(&mut s.ddim.guided_steps, sm.ddim_guided_steps);
            if let Some(r) = sm.ddim_reward {
                s.ddim.reward_on = r.into();
            }
            if let Some(r) = sm.flow_reward {
                c.flow_reward = r.into();
            }
            if let Some(k) = sm.flow_guided_steps {
                c.flow_guided_steps = Some(k);
            }
            if let Some(g) = sm.generator {
                c.generator = match g {
                    GeneratorKey::Flow => Generator::Flow,
                    GeneratorKey::Ddim => Generator::Ddim(s.ddim),
                };
            }
            if let Some(r) = sm.rescale {
                c.rescale = match r {
                    RescaleKey::BatchNorm => GradRescale::BatchNorm,
                    RescaleKey::Raw => GradRescale::Raw,
                };
            }
        }
        if let Some(w) = &self.warm {
            if let Some(src) = w.source {
                s.warm = match src {
                    WarmSourceKey::Cfm => Some(WarmSource::CfmSample),
                    WarmSourceKey::Refined => Some(WarmSource::Refined),
                    WarmSourceKey::None => None,
                };
            }
            if let Some(tau) = w.tau {
                if self.sampler.as_ref().is_some_and(|sm| sm.warm_schedule.is_some()) {
                    return Err(KeyError::new("warm.tau", "give either warm.tau or sampler.warm_schedule, not both"));
                }
                if !(tau.is_finite() && (0.0..1.0).contains(&tau)) {
                    return Err(KeyError::new("warm.tau", "must lie in [0, 1)"));
                }
                s.warm_tau = Some(tau);
            }
            set(&mut s.restart_clearance_m, w.restart_clearance_m);
            set(&mut s.restart_steps, w.restart_steps);
        }
        if let Some(g) = &self.guidance {
            let p = &mut s.sampler.guidance;
            set(&mut p.scale, g.scale);
            set(&mut p.radius_m, g.radius_m);
            set(&mut p.alpha, g.alpha);
            set(&mut p.top_weights, g.top_weights);
        }
        if let Some(r) = &self.refine {
            set(&mut s.refine.samples, r.samples);
            set(&mut s.refine.lambda, r.lambda);
            set(&mut s.refine.iterations, r.iterations);
            if let Some(sg) = r.sigma {
                s.refine.sigma = vec2(sg);
            }
            set(&mut s.modes, r.modes);
            set(&mut s.diversity_m, r.diversity_m);
            set(&mut s.diversity_steps, r.diversity_steps);
            set(&mut s.keep_previous_plan, r.keep_previous_plan);
            set(&mut s.keep_braking_plan, r.keep_braking_plan);
            set(&mut s.goal_plan_speed, r.goal_plan_speed);
        }
        if let Some(m) = &self.mppi {
            set(&mut s.mppi.samples, m.samples);
            set(&mut s.mppi.lambda, m.lambda);
            set(&mut s.mppi.iterations, m.iterations);
            if let Some(sg) = m.sigma {
                s.mppi.sigma = vec2(sg);
            }
        }
        if let Some(c) = &self.cost {
            let p = &mut s.cost;
            set(&mut p.goal_weight, c.goal_weight);
            set(&mut p.proximity_weight, c.proximity_weight);
            set(&mut p.proximity_decay, c.proximity_decay);
            set(&mut p.beta, c.beta);
            set(&mut p.radius_m, c.radius_m);
            set(&mut p.smooth_weight, c.smooth_weight);
            set(&mut p.terminal_weight, c.terminal_weight);
            set(&mut p.selection_weight, c.selection_weight);
            set(&mut p.proximity_cap, c.proximity_cap);
            set(&mut p.speed_weight, c.speed_weight);
            set(&mut p.speed_limit_mps, c.speed_limit_mps);
            set(&mut p.speed_zone_m, c.speed_zone_m);
            set(&mut p.speed_towards_humans, c.speed_towards_humans);
            set(&mut p.prediction_margin_gain, c.prediction_margin_gain);
            set(&mut p.prediction_margin_max_m, c.prediction_margin_max_m);
            set(&mut p.prediction_margin_min_speed_mps, c.prediction_margin_min_speed_mps);
        }
        if let Some(a) = &self.anytime {
            let p = &mut s.anytime;
            if let Some(b) = a.budget_ms {
                if !(b.is_finite() && b >= 0.0) {
                    return Err(KeyError::new(
                        "anytime.budget_ms",
                        "must be a finite number of ms, ≥ 0 (0: no budget)",
                    ));
                }
                p.budget_ms = b;
            }
            if let Some(m) = a.margin {
                if !(m.is_finite() && m >= 0.0) {
                    return Err(KeyError::new("anytime.margin", "must be a finite number ≥ 0"));
                }
                p.margin = m;
            }
            if let Some(r) = a.release {
                if !(r > 0.0 && r <= 1.0) {
                    return Err(KeyError::new("anytime.release", "must be in (0, 1]"));
                }
                p.release = r;
            }
        }
        if let Some(v) = self.dynamics.as_ref().and_then(|d| d.max_speed_mps) {
            // NaN and non-positive speeds are refused; inf (no limit) is allowed.
            if v.is_nan() || v <= 0.0 {
                return Err(KeyError::new("dynamics.max_speed_mps", "must be a speed above 0 m/s (inf: no limit)"));
            }
            s.max_speed_mps = v;
        }
        if let Some(k) = &self.safety {
            let p = &mut s.safety;
            set(&mut p.enabled, k.enabled);
            set(&mut p.radius_m, k.radius_m);
            set(&mut p.lookahead_steps, k.lookahead_steps);
            set(&mut p.hold_steps, k.hold_steps);
        }
        if let Some(k) = &self.goal_hold {
            let p = &mut s.goal_hold;
            set(&mut p.radius_m, k.radius_m);
            set(&mut p.clearance_m, k.clearance_m);
            set(&mut p.lookahead_steps, k.lookahead_steps);
        }
        Ok(())
    }
}
