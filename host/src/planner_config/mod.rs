//! Planner configuration files: `--planner-config FILE.toml` and `--set KEY=VALUE`.
//!
//! A file states the values that differ from the reference (reference.md §3–§6; the core's
//! `CfmPlannerConfig::reference` and `MppiPlannerConfig::reference`). Every key is optional and
//! unknown keys are errors. Layers, lowest first, each over the one below:
//!
//! 1. the reference values for the robot;
//! 2. the file's top level;
//! 3. its `[robot.<kind>]` table (`unicycle`, `double-integrator`, `single-integrator`);
//! 4. its `[planner.<name>]` table (`mppi`, `cfm`, `cfm-mppi`, `cfm-mppi-star`);
//! 5. its `[planner.<name>.robot.<kind>]` table;
//! 6. the `--set` overrides, which may name the same tables (`--set planner.mppi.cost.goal_weight=0.6`).
//!
//! `sampler.w_safe_scale` multiplies the final `w_safe`, and `warm.tau` rebuilds the warm
//! schedule from the final cold schedule; a higher layer replaces either instead of
//! compounding it.
//!
//! ```toml
//! [sampler]
//! w_safe_scale = 2.0          # every block's safety weight × 2
//! [cost]
//! goal_weight = 0.6           # MPPI goal pull × 6
//! terminal_weight = 0.6
//! [robot.double-integrator.refine]
//! sigma = [0.4, 0.4]
//! [planner.mppi.mppi]
//! samples = 2000
//! ```
//!
//! Without `--planner-config` the planners use the built-in default, `configs/default.toml`
//! (compiled in); `configs/reference.toml` spells out every reference value. The names
//! `default` and `reference` stand for those two files when no file of that name exists.
//! Results record the configuration by name and the SHA-256 of its bytes ([`ConfigLabel`]).

pub mod schema;

use crate::planners;
use anyhow::{Context, Result, anyhow, bail};
use flowmppi_core::{
    Robot, RobotKind,
    guidance::sampler::DdimConfig,
    planner::{CfmPlannerConfig, MppiPlannerConfig, Refinement},
};
use schema::{ExtendsKey, KeyError, Layer, Settings, SizeKey};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// The built-in default configuration's text (`configs/default.toml`).
pub const DEFAULT_TOML: &str = include_str!("../../../configs/default.toml");
/// The reference configuration's text (`configs/reference.toml`).
pub const REFERENCE_TOML: &str = include_str!("../../../configs/reference.toml");

/// Robot names of `[robot.<kind>]` tables.
pub const ROBOT_KEYS: &[&str] = &["unicycle", "double-integrator", "single-integrator"];

/// How a configuration is recorded in results.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigLabel {
    /// File name (without directories), or `default` / `reference` for the built-in files.
    pub name: String,
    /// First 16 hex digits of the SHA-256 of the file's bytes (`sha256sum FILE`).
    pub sha256: String,
    /// The `--set` overrides, `KEY=VALUE` joined by `;` (empty without any).
    pub sets: String,
}

impl std::fmt::Display for ConfigLabel {
    /// `config=NAME config_sha256=HEX16`, then ` config_set=K=V;K=V` when there are overrides.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "config={} config_sha256={}", self.name, self.sha256)?;
        if !self.sets.is_empty() {
            write!(f, " config_set={}", self.sets)?;
        }
        Ok(())
    }
}

/// A planner configuration: a file's layers and the `--set` overrides on top.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerConfig {
    label: ConfigLabel,
    /// The built-in layer the file extends (`extends = "default"`), below the file.
    base: Option<Layer>,
    file: Layer,
    sets: Layer,
}

fn sha256_16(bytes: &[u8]) -> String {
    let d = Sha256::digest(bytes);
    d.iter().take(8).map(|b| format!("{b:02x}")).collect()
}

/// Checks the robot and planner table names and how they nest.
fn check_tables(layer: &Layer, at: &str, robot_ok: bool, planner_ok: bool) -> Result<(), KeyError> {
    let err = |key: String, reason: &str| KeyError { key, reason: reason.to_owned() };
    if layer.extends.is_some() && !planner_ok {
        return Err(err(format!("{at}extends"), "only at the top level of a file"));
    }
    // One robot per robot kind: every planner of a comparison drives the same one.
    if layer.dynamics.is_some() && !(at.is_empty() || at == "robot.double-integrator.") {
        return Err(err(
            format!("{at}dynamics"),
            "only at the top level or in [robot.double-integrator] (the robot's limits are the same for every planner; the unicycle's speed is its control limit)",
        ));
    }
    if let Some(r) = &layer.robot {
        if !robot_ok {
            return Err(err(format!("{at}robot"), "robot tables cannot nest here"));
        }
        for (k, l) in r {
            if !ROBOT_KEYS.contains(&k.as_str()) {
                return Err(err(format!("{at}robot.{k}"), &format!("unknown robot; known: {}", ROBOT_KEYS.join(", "))));
            }
            check_tables(l, &format!("{at}robot.{k}."), false, false)?;
        }
    }
    if let Some(p) = &layer.planner {
        if !planner_ok {
            return Err(err(format!("{at}planner"), "planner tables cannot nest here"));
        }
        for (k, l) in p {
            if !planners::NAMES.contains(&k.as_str()) {
                return Err(err(
                    format!("{at}planner.{k}"),
                    &format!("unknown planner; known: {}", planners::NAMES.join(", ")),
                ));
            }
            check_tables(l, &format!("{at}planner.{k}."), true, false)?;
        }
    }
    Ok(())
}

/// The layers of `layer` that apply to `planner` on `robot`, lowest first.
fn layers_for<'a>(layer: &'a Layer, planner: &str, robot: &str) -> Vec<&'a Layer> {
    let mut out = vec![layer];
    out.extend(layer.robot.as_ref().and_then(|r| r.get(robot)));
    if let Some(p) = layer.planner.as_ref().and_then(|p| p.get(planner)) {
        out.push(p);
        out.extend(p.robot.as_ref().and_then(|r| r.get(robot)));
    }
    out
}

/// The reference values for `kind`, as [`Settings`].
pub fn reference_settings(kind: RobotKind) -> Settings {
    let c = CfmPlannerConfig::reference(kind, Refinement::ModeSelective);
    let m = MppiPlannerConfig::reference(kind);
    Settings {
        size: SizeKey::Paper,
        frame: c.axis,
        normals: c.normals,
        horizon: c.horizon,
        warm: c.warm,
        sampler: c.sampler,
        refine: c.mppi,
        modes: c.modes,
        arrival_speed: c.arrival_speed,
        diversity_m: c.diversity_m,
        diversity_steps: c.diversity_steps,
        restart_clearance_m: c.restart_clearance_m,
        restart_steps: c.restart_steps,
        keep_previous_plan: c.keep_previous_plan,
        keep_braking_plan: c.keep_braking_plan,
        goal_plan_speed: c.goal_plan_speed,
        max_speed_mps: f32::INFINITY,
        mppi: m.mppi,
        cost: c.cost,
        safety: flowmppi_core::safety::SafetyConfig::default(),
        goal_hold: flowmppi_core::goal_hold::GoalHoldConfig::default(),
        anytime: crate::anytime::AnytimeParams::OFF,
        w_safe_scale: 1.0,
        warm_tau: None,
        ddim: DdimConfig::default(),
    }
}

/// The reference values of `planner` for `kind`: [`reference_settings`], and for the
/// diffusion baselines (`diff-mppi`, `diff-mppi-star`) the paper's DDIM sampling
/// (`CfmPlannerConfig::diffusion`: 50 steps, the last 10 guided, `w_safe` =
/// `[0.1, 0.2, 0.3, 0.4, 0.5]`, cold at every step).
pub fn reference_settings_for(planner: &str, kind: RobotKind) -> Settings {
    let mut s = reference_settings(kind);
    if planners::is_diffusion(planner) {
        let d = CfmPlannerConfig::reference_diffusion(kind, Refinement::ModeSelective);
        (s.sampler, s.warm) = (d.sampler, d.warm);
    }
    s
}

/// Splits `KEY=VALUE` and parses the value as TOML (a bare word that is not TOML is a string:
/// `frame=world`).
///
/// # Errors
/// No `=`, or an empty key.
pub fn parse_set(s: &str) -> Result<(String, toml::Value)> {
    let (k, v) = s.split_once('=').ok_or_else(|| anyhow!("--set {s:?}: expected KEY=VALUE"))?;
    let (k, v) = (k.trim(), v.trim());
    if k.is_empty() || k.split('.').any(str::is_empty) {
        bail!("--set {s:?}: the key must be dotted names, e.g. sampler.w_safe_scale");
    }
    let value = match toml::from_str::<toml::Table>(&format!("v = {v}")) {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| toml::Value::String(v.to_owned())),
        Err(_) => toml::Value::String(v.to_owned()),
    };
    Ok((k.to_owned(), value))
}

fn insert_dotted(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<()> {
    let mut parts = key.split('.').peekable();
    let mut t = table;
    while let Some(p) = parts.next() {
        if parts.peek().is_none() {
            t.insert(p.to_owned(), value);
            return Ok(());
        }
        let entry = t.entry(p.to_owned()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| anyhow!("--set {key}: {p} is a value, not a table"))?;
    }
    Ok(())
}

impl PlannerConfig {
    /// Parses a configuration's text; `name` labels it in errors and results.
    ///
    /// # Errors
    /// TOML syntax, unknown keys, values of the wrong type (each with its line), and unknown
    /// robot or planner tables.
    pub fn parse(name: &str, text: &str) -> Result<Self> {
        let file: Layer = toml::from_str(text).map_err(|e| anyhow!("{name}: {e}"))?;
        check_tables(&file, "", true, true).map_err(|e| anyhow!("{name}: {e}"))?;
        // A file that extends the default is recorded by the hash of both texts.
        let (base, hashed) = match file.extends {
            Some(ExtendsKey::Default) => {
                let base: Layer = toml::from_str(DEFAULT_TOML).map_err(|e| anyhow!("configs/default.toml: {e}"))?;
                (Some(base), format!("{DEFAULT_TOML}{text}"))
            }
            Some(ExtendsKey::Reference) | None => (None, text.to_owned()),
        };
        if base.as_ref().is_some_and(|b| b.extends.is_some()) {
            bail!("configs/default.toml: the default cannot extend another configuration");
        }
        let label = ConfigLabel { name: name.to_owned(), sha256: sha256_16(hashed.as_bytes()), sets: String::new() };
        Ok(Self { label, base, file, sets: Layer::default() })
    }

    /// Reads a configuration file. `default` and `reference` name the built-in files when no
    /// file of that name exists.
    ///
    /// # Errors
    /// As [`PlannerConfig::parse`], and I/O.
    pub fn from_file(path: &Path) -> Result<Self> {
        if !path.exists() {
            match path.to_str() {
                Some("default") => return Ok(Self::builtin()),
                Some("reference") => return Ok(Self::reference()),
                _ => {}
            }
        }
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        Self::parse(&path.display().to_string(), &text).map(|mut c| {
            c.label.name = name;
            c
        })
    }

    /// The built-in default (`configs/default.toml`).
    pub fn builtin() -> Self {
        // Checked by the tests: the shipped file parses.
        Self::parse("default", DEFAULT_TOML).unwrap_or_else(|e| panic!("configs/default.toml is invalid: {e}"))
    }

    /// The reference (`configs/reference.toml`).
    pub fn reference() -> Self {
        Self::parse("reference", REFERENCE_TOML).unwrap_or_else(|e| panic!("configs/reference.toml is invalid: {e}"))
    }

    /// This configuration with one more override, `KEY=VALUE` ([`parse_set`]); a later
    /// override of the same key replaces an earlier one.
    ///
    /// # Errors
    /// A malformed override, or a key or value the schema does not take.
    pub fn with_set(&self, set: &str) -> Result<Self> {
        let (key, value) = parse_set(set)?;
        let mut table = toml::Table::try_from(&self.sets).context("internal: overrides as a table")?;
        insert_dotted(&mut table, &key, value)?;
        let sets: Layer = toml::Value::Table(table).try_into().map_err(|e| anyhow!("--set {set}: {e}"))?;
        check_tables(&sets, "", true, true).map_err(|e| anyhow!("--set {set}: {e}"))?;
        if sets.extends.is_some() {
            bail!("--set {set}: extends belongs in a file (--planner-config default names the default)");
        }
        let mut out = self.clone();
        out.sets = sets;
        let mut all: Vec<&str> = if out.label.sets.is_empty() { vec![] } else { out.label.sets.split(';').collect() };
        all.push(set);
        out.label.sets = all.join(";");
        Ok(out)
    }

    /// How results record this configuration.
    pub fn label(&self) -> &ConfigLabel {
        &self.label
    }

    /// Every setting for `planner` on `kind`, checked.
    ///
    /// # Errors
    /// A key whose value breaks its invariant (named, with the invariant).
    pub fn settings(&self, planner: &str, kind: RobotKind) -> Result<Settings> {
        let robot = kind.name();
        let ctx = |e: KeyError| anyhow!("config {} ({planner}, {robot}): {e}", self.label.name);
        let mut s = reference_settings_for(planner, kind);
        let base = self.base.as_ref().map(|b| layers_for(b, planner, robot)).unwrap_or_default();
        let layers = base
            .into_iter()
            .chain(layers_for(&self.file, planner, robot))
            .chain(layers_for(&self.sets, planner, robot));
        for layer in layers {
            layer.apply(&mut s).map_err(ctx)?;
        }
        let mut s = s.finish().map_err(ctx)?;
        if kind != RobotKind::DoubleIntegrator {
            // Only the double integrator reads it; the others keep their text and hash.
            s.max_speed_mps = f32::INFINITY;
        }
        s.cfm(Refinement::ModeSelective).validate().map_err(|e| ctx(KeyError::from_core(e, "refine")))?;
        s.mppi_planner().validate().map_err(|e| ctx(KeyError::from_core(e, "mppi")))?;
        s.safety.validate().map_err(|e| ctx(KeyError::from_core(e, "safety")))?;
        s.goal_hold.validate().map_err(|e| ctx(KeyError::from_core(e, "goal_hold")))?;
        let (most, size) = match s.size {
            SizeKey::Paper => (planners::PAPER_MODES, "paper"),
            SizeKey::Mcu => (planners::MCU_MODES, "mcu"),
        };
        if s.modes > most {
            return Err(ctx(KeyError {
                key: "refine.modes".into(),
                reason: format!("at most {most} at size {size:?}"),
            }));
        }
        Ok(s)
    }

    /// The robot model `planner` on `kind` plans for and the simulated robot is: the
    /// reference model with the configuration's `dynamics` keys ([`Settings::robot`]).
    ///
    /// # Errors
    /// As [`PlannerConfig::settings`].
    pub fn robot(&self, planner: &str, kind: RobotKind) -> Result<Robot> {
        Ok(self.settings(planner, kind)?.robot(kind))
    }

    /// The resolved settings of `planner` on `kind` as a TOML file with every key that
    /// planner reads (plain MPPI reads `horizon`, `mppi` and `cost`; the CFM planners all but
    /// `mppi`), so that two configurations that plan alike give the same text.
    ///
    /// # Errors
    /// As [`PlannerConfig::settings`].
    pub fn resolved_toml(&self, planner: &str, kind: RobotKind) -> Result<String> {
        let mut l = self.settings(planner, kind)?.to_layer();
        if planner == "mppi" {
            (l.frame, l.warm, l.sampler, l.guidance, l.refine) = (None, None, None, None, None);
        } else {
            l.mppi = None;
        }
        toml::to_string(&l).context("writing the resolved configuration")
    }
}

impl Settings {
    /// The CFM planner configuration with `refinement`.
    pub fn cfm(&self, refinement: Refinement) -> CfmPlannerConfig {
        CfmPlannerConfig {
            sampler: self.sampler.clone(),
            mppi: self.refine,
            cost: self.cost,
            horizon: self.horizon,
            refinement,
            warm: self.warm,
            axis: self.frame,
            modes: self.modes,
            arrival_speed: self.arrival_speed,
            diversity_m: self.diversity_m,
            diversity_steps: self.diversity_steps,
            restart_clearance_m: self.restart_clearance_m,
            restart_steps: self.restart_steps,
            keep_previous_plan: self.keep_previous_plan,
            keep_braking_plan: self.keep_braking_plan,
            goal_plan_speed: self.goal_plan_speed,
            normals: self.normals,
        }
    }

    /// The plain MPPI planner's configuration.
    pub fn mppi_planner(&self) -> MppiPlannerConfig {
        MppiPlannerConfig { mppi: self.mppi, cost: self.cost, horizon: self.horizon, normals: self.normals }
    }

    /// Every setting as a layer (a complete file).
    pub fn to_layer(&self) -> Layer {
        use flowmppi_core::{
            guidance::sampler::{Generator, GradRescale, RewardOn},
            planner::{FrameAxis, WarmSource},
            refine::mppi::HorizonMode,
            rng::NormalMethod,
        };
        use schema::*;
        let c = &self.cost;
        // The speed term's keys are written only when it is on, as for the safety filter
        // below: every configuration without one keeps its resolved text and hash.
        let speed = (c.speed_weight > 0.0).then_some(c);
        let margin = (c.prediction_margin_gain > 0.0).then_some(c);
        let restart = self.restart_clearance_m > 0.0;
        let g = &self.sampler.guidance;
        let ddim = match self.sampler.generator {
            Generator::Flow => None,
            Generator::Ddim(d) => Some(d),
        };
        Layer {
            extends: None,
            // Only at "mcu", so that the resolved text of a paper-size configuration (and the
            // sweep's run keys) stays what it was before sizes existed.
            size: (self.size == SizeKey::Mcu).then_some(SizeKey::Mcu),
            // Only for the ziggurat, so that every configuration before it keeps its text.
            normals: (self.normals == NormalMethod::Ziggurat).then_some(NormalsKey::Ziggurat),
            frame: Some(match self.frame {
                FrameAxis::Heading => FrameKey::Heading,
                FrameAxis::World => FrameKey::World,
            }),
            horizon: Some(match self.horizon {
                HorizonMode::Shrinking { episode_steps } => {
                    HorizonKeys { mode: Some(HorizonModeKey::Shrinking), episode_steps: Some(episode_steps) }
                }
                HorizonMode::Receding => HorizonKeys { mode: Some(HorizonModeKey::Receding), episode_steps: None },
            }),
            warm: Some(WarmKeys {
                source: Some(match self.warm {
                    Some(WarmSource::CfmSample) => WarmSourceKey::Cfm,
                    Some(WarmSource::Refined) => WarmSourceKey::Refined,
                    None => WarmSourceKey::None,
                }),
                tau: None,
                // Only when on, so that every configuration without a restart keeps its
                // resolved text and hash.
                restart_clearance_m: restart.then_some(self.restart_clearance_m),
                restart_steps: restart.then_some(self.restart_steps),
            }),
            sampler: Some(SamplerKeys {
                cold_schedule: Some(self.sampler.cold_schedule.to_vec()),
                warm_schedule: Some(self.sampler.warm_schedule.to_vec()),
                w_safe: Some(self.sampler.w_safe.to_vec()),
                w_safe_scale: None,
                goal_weight: Some(self.sampler.goal_weight),
                markup: Some(self.sampler.markup),
                rescale: Some(match self.sampler.rescale {
                    GradRescale::BatchNorm => RescaleKey::BatchNorm,
                    GradRescale::Raw => RescaleKey::Raw,
                }),
                history: Some(self.sampler.history),
                arrival_speed: Some(self.arrival_speed),
                // Written only for DDIM, so that a flow planner's resolved text stays as it was.
                generator: match self.sampler.generator {
                    Generator::Flow => None,
                    Generator::Ddim(_) => Some(GeneratorKey::Ddim),
                },
                ddim_steps: ddim.map(|d| d.steps),
                ddim_guided_steps: ddim.map(|d| d.guided_steps),
                ddim_reward: ddim.map(|d| d.reward_on.into()),
                // Written only for the flow and where they depart from the reference, so that
                // the resolved text (and run key) of the reference and of DDIM stays as it was.
                flow_reward: (ddim.is_none() && self.sampler.flow_reward != RewardOn::Predicted)
                    .then_some(self.sampler.flow_reward.into()),
                flow_guided_steps: self.sampler.flow_guided_steps.filter(|_| ddim.is_none()),
            }),
            guidance: Some(GuidanceKeys {
                scale: Some(g.scale),
                radius_m: Some(g.radius_m),
                alpha: Some(g.alpha),
                top_weights: Some(g.top_weights),
            }),
            refine: Some(RefineKeys {
                samples: Some(self.refine.samples),
                lambda: Some(self.refine.lambda),
                sigma: Some([self.refine.sigma.x, self.refine.sigma.y]),
                iterations: Some(self.refine.iterations),
                modes: Some(self.modes),
                diversity_m: Some(self.diversity_m),
                diversity_steps: Some(self.diversity_steps),
                // Only when on, so that every configuration without it keeps its resolved
                // text and hash.
                keep_previous_plan: self.keep_previous_plan.then_some(true),
                keep_braking_plan: self.keep_braking_plan.then_some(true),
                goal_plan_speed: (self.goal_plan_speed > 0.0).then_some(self.goal_plan_speed),
            }),
            mppi: Some(MppiKeys {
                samples: Some(self.mppi.samples),
                lambda: Some(self.mppi.lambda),
                sigma: Some([self.mppi.sigma.x, self.mppi.sigma.y]),
                iterations: Some(self.mppi.iterations),
            }),
            cost: Some(CostKeys {
                goal_weight: Some(c.goal_weight),
                proximity_weight: Some(c.proximity_weight),
                proximity_decay: Some(c.proximity_decay),
                beta: Some(c.beta),
                radius_m: Some(c.radius_m),
                smooth_weight: Some(c.smooth_weight),
                terminal_weight: Some(c.terminal_weight),
                selection_weight: Some(c.selection_weight),
                proximity_cap: Some(c.proximity_cap),
                speed_weight: speed.map(|c| c.speed_weight),
                speed_limit_mps: speed.map(|c| c.speed_limit_mps),
                speed_zone_m: speed.map(|c| c.speed_zone_m),
                speed_towards_humans: speed.map(|c| c.speed_towards_humans),
                // Only when on, so that every configuration without it keeps its text and hash.
                prediction_margin_gain: margin.map(|c| c.prediction_margin_gain),
                prediction_margin_max_m: margin.map(|c| c.prediction_margin_max_m),
                // Only when set, so that the margin's configurations from before the key keep
                // their text and hash.
                prediction_margin_min_speed_mps: margin
                    .map(|c| c.prediction_margin_min_speed_mps)
                    .filter(|s0| *s0 > 0.0),
            }),
            // Only when on, so that the resolved text (and the sweep's run keys) of every
            // configuration without a filter stays what it was before the filter existed.
            safety: self.safety.enabled.then_some(SafetyKeys {
                enabled: Some(true),
                radius_m: Some(self.safety.radius_m),
                lookahead_steps: Some(self.safety.lookahead_steps),
                hold_steps: Some(self.safety.hold_steps),
            }),
            // Only when on, for the same reason.
            goal_hold: self.goal_hold.is_on().then_some(GoalHoldKeys {
                radius_m: Some(self.goal_hold.radius_m),
                clearance_m: Some(self.goal_hold.clearance_m),
                lookahead_steps: Some(self.goal_hold.lookahead_steps),
            }),
            // Only when set, for the same reason.
            anytime: self.anytime.is_on().then_some(AnytimeKeys {
                budget_ms: Some(self.anytime.budget_ms),
                margin: Some(self.anytime.margin),
                release: Some(self.anytime.release),
            }),
            // Only when set, for the same reason.
            dynamics: self
                .max_speed_mps
                .is_finite()
                .then_some(DynamicsKeys { max_speed_mps: Some(self.max_speed_mps) }),
            robot: None,
            planner: None,
        }
    }

    /// The robot model these settings drive, for `kind`: the reference's, with the double
    /// integrator's `dynamics.max_speed_mps`. The planners' rollouts and the simulated robot
    /// both use it.
    pub fn robot(&self, kind: RobotKind) -> Robot {
        kind.model().with_max_speed(self.max_speed_mps)
    }
}

/// The command-line side of a planner configuration, shared by `eval`, `plot`, `bench`,
/// `sweep` and `anatomy`.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct PlannerConfigArgs {
    /// Planner configuration file (TOML; see `configs/`). Keys it leaves out keep the
    /// reference values. Without it: the built-in default, `configs/default.toml`.
    #[arg(long, value_name = "FILE")]
    pub planner_config: Option<PathBuf>,
    /// Overrides one key after the file, e.g. `--set sampler.w_safe_scale=2` or
    /// `--set planner.mppi.cost.goal_weight=0.6`; repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Shorthand for `--set frame=…` (`heading` or `world`).
    #[arg(long, value_enum)]
    pub frame: Option<planners::FrameArg>,
    /// Shorthand for `--set warm.source=…` (`cfm`, `refined` or `none`).
    #[arg(long, value_enum)]
    pub warm_from: Option<planners::WarmArg>,
    /// Shorthand for `--set warm.tau=…`.
    #[arg(long)]
    pub warm_tau: Option<f32>,
    /// Shorthand for `--set horizon.mode=…`: `shrinking` (every plan ends at the episode's
    /// end, the paper's protocol) or `receding` (the full horizon at every step).
    #[arg(long, value_enum)]
    pub horizon: Option<HorizonArg>,
}

/// `--horizon`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum HorizonArg {
    /// Every plan ends at the episode's end.
    Shrinking,
    /// The planner's full horizon at every step.
    Receding,
}

impl PlannerConfigArgs {
    /// The configuration these arguments describe.
    ///
    /// # Errors
    /// An unreadable or invalid file, or an invalid override.
    pub fn load(&self) -> Result<PlannerConfig> {
        let mut c = match &self.planner_config {
            Some(p) => PlannerConfig::from_file(p)?,
            None => PlannerConfig::builtin(),
        };
        if let Some(f) = self.frame {
            c = c.with_set(&format!("frame={}", f.key()))?;
        }
        if let Some(w) = self.warm_from {
            c = c.with_set(&format!("warm.source={}", w.key()))?;
        }
        if let Some(t) = self.warm_tau {
            c = c.with_set(&format!("warm.tau={t}"))?;
        }
        if let Some(h) = self.horizon {
            let mode = match h {
                HorizonArg::Shrinking => "shrinking",
                HorizonArg::Receding => "receding",
            };
            c = c.with_set(&format!("horizon.mode={mode}"))?;
        }
        for s in &self.set {
            c = c.with_set(s)?;
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests;
