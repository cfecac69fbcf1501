//! `flowmppi._native`: the Python module of flowmppi (PyO3, abi3), wrapped by the pure-Python
//! package `flowmppi` (`python/flowmppi/`).
//!
//! Arrays in and out are numpy `float32` (anything array-like is converted); the layouts are
//! - robot state: `(5,)` = `[x, y, heading, vx, vy]` (m, rad, m/s), world frame;
//! - goal: `(2,)` = `[x, y]` (m);
//! - humans: `(n, 4)` = `[x, y, vx, vy]` per row (m, m/s); `None` or an empty array for none;
//! - controls: `(2,)`, a sequence `(h, 2)`, in the robot model's units (unicycle `(v, ω)`,
//!   double integrator `(a_x, a_y)`).
//!
//! Bad input raises `ValueError` (the core's message for what the core rejects), never a crash.
//! Planners, crowds, suites and the episode driver are the Rust host's own
//! (`flowmppi_host::planners::build_with`, `env`, `data::suite`, `eval::runner::run_episode`),
//! so a Python episode gives the Rust evaluation's bits.

use anyhow::Context;
use clap::ValueEnum;
use flowmppi_core::{
    Human, Observation, Planner as CorePlanner, Robot as CoreRobot, RobotKind, RobotModel, RobotState, Vec2,
};
use flowmppi_host::data::suite::{self, Suite as HostSuite};
use flowmppi_host::env::Environment as HostEnvironment;
use flowmppi_host::env::{SfmParams, SocialForceEnv};
use flowmppi_host::eval::metrics::{COLLISION_RADIUS, DEFAULT_DEADLINE_MS, EpisodeMetrics, MetricsAccumulator};
use flowmppi_host::eval::runner::{EpisodeConfig, Record, WORKER_STACK_BYTES, run_episode};
use flowmppi_host::eval::scenario::{EnvKind, EnvSource};
use flowmppi_host::planner_config::PlannerConfig;
use flowmppi_host::planners;
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyList};
use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

// ---- conversions --------------------------------------------------------------------------

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// An anyhow error with its causes, `outer: inner: …`.
fn chain_error(e: anyhow::Error) -> PyErr {
    PyValueError::new_err(format!("{e:#}"))
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic inside the Rust code while locked would already have raised; the data stays
    // usable (the core keeps its own invariants).
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// `ob` as a float32 array (converting lists and other dtypes), with its shape.
fn f32_array<'py>(ob: &Bound<'py, PyAny>, what: &str) -> PyResult<PyArrayLikeDyn<'py, f32, AllowTypeChange>> {
    ob.extract::<PyArrayLikeDyn<'py, f32, AllowTypeChange>>()
        .map_err(|e| PyValueError::new_err(format!("{what}: not an array of numbers ({e})")))
}

/// Exactly `N` numbers, shape `(N,)`.
fn fixed<const N: usize>(ob: &Bound<'_, PyAny>, what: &str, layout: &str) -> PyResult<[f32; N]> {
    let a = f32_array(ob, what)?;
    if a.shape() != [N] {
        return Err(PyValueError::new_err(format!("{what} must have shape ({N},) = {layout}, got {:?}", a.shape())));
    }
    let v = a.as_array();
    Ok(std::array::from_fn(|i| v[i]))
}

fn robot_state(ob: &Bound<'_, PyAny>) -> PyResult<RobotState> {
    let [x, y, heading, vx, vy] = fixed::<5>(ob, "robot_state", "[x, y, heading, vx, vy]")?;
    Ok(RobotState { pos: Vec2::new(x, y), heading, vel: Vec2::new(vx, vy) })
}

fn vec2(ob: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec2> {
    let [x, y] = fixed::<2>(ob, what, "[x, y]")?;
    Ok(Vec2::new(x, y))
}

/// Humans `(n, 4)` into `out` (cleared first); `None` or an empty array is no human.
fn humans_into(ob: Option<&Bound<'_, PyAny>>, out: &mut Vec<Human>) -> PyResult<()> {
    out.clear();
    let Some(ob) = ob.filter(|o| !o.is_none()) else { return Ok(()) };
    let a = f32_array(ob, "humans")?;
    if a.len() == 0 {
        return Ok(());
    }
    let shape = a.shape();
    if shape.len() != 2 || shape[1] != 4 {
        return Err(PyValueError::new_err(format!(
            "humans must have shape (n, 4) = [x, y, vx, vy] per row, got {shape:?}"
        )));
    }
    let v = a.as_array();
    out.extend((0..shape[0]).map(|i| Human::new(Vec2::new(v[[i, 0]], v[[i, 1]]), Vec2::new(v[[i, 2]], v[[i, 3]]))));
    Ok(())
}

fn state_array<'py>(py: Python<'py>, s: &RobotState) -> Bound<'py, PyArray1<f32>> {
    PyArray1::from_slice(py, &[s.pos.x, s.pos.y, s.heading, s.vel.x, s.vel.y])
}

fn vec2_array<'py>(py: Python<'py>, v: Vec2) -> Bound<'py, PyArray1<f32>> {
    PyArray1::from_slice(py, &[v.x, v.y])
}

fn rows<'py, T>(py: Python<'py>, items: &[T], width: usize, row: impl Fn(&T) -> Vec<f32>) -> Bound<'py, PyArray2<f32>> {
    let flat: Vec<f32> = items.iter().flat_map(row).collect();
    // `flat` has exactly `items.len() * width` entries by construction of `row`.
    let a = Array2::from_shape_vec((items.len(), width), flat).unwrap_or_else(|_| Array2::zeros((0, width)));
    PyArray2::from_owned_array(py, a)
}

fn seq_array<'py>(py: Python<'py>, seq: &[Vec2]) -> Bound<'py, PyArray2<f32>> {
    rows(py, seq, 2, |u| vec![u.x, u.y])
}

fn humans_array<'py>(py: Python<'py>, humans: &[Human]) -> Bound<'py, PyArray2<f32>> {
    rows(py, humans, 4, |h| vec![h.pos.x, h.pos.y, h.vel.x, h.vel.y])
}

fn states_array<'py>(py: Python<'py>, states: &[RobotState]) -> Bound<'py, PyArray2<f32>> {
    rows(py, states, 5, |s| vec![s.pos.x, s.pos.y, s.heading, s.vel.x, s.vel.y])
}

fn robot_kind(dynamics: &str) -> PyResult<RobotKind> {
    match dynamics.replace('_', "-").as_str() {
        "unicycle" => Ok(RobotKind::Unicycle),
        "double-integrator" => Ok(RobotKind::DoubleIntegrator),
        "single-integrator" => Ok(RobotKind::SingleIntegrator),
        _ => Err(PyValueError::new_err(format!(
            "unknown dynamics {dynamics:?}; known: unicycle, double-integrator, single-integrator"
        ))),
    }
}

/// Model blobs read from files or given as bytes, each kept for the life of the process (the
/// planners borrow their model); the same bytes are stored once.
static MODELS: Mutex<Vec<&'static [u8]>> = Mutex::new(Vec::new());

fn keep_model(bytes: &[u8]) -> PyResult<&'static [u8]> {
    flowmppi_core::prior::Field::from_blob(bytes).map_err(|e| value_error(format!("not a valid model blob: {e}")))?;
    let mut models = lock(&MODELS);
    if let Some(m) = models.iter().find(|m| **m == bytes) {
        return Ok(m);
    }
    let leaked: &'static [u8] = Box::leak(bytes.to_vec().into_boxed_slice());
    models.push(leaked);
    Ok(leaked)
}

/// `None`: the host's default (f32 `mlp-h128`); bytes: a blob; a str naming a shipped model
/// (`mlp-h128`, `mlp-h128-int8`, `tf-d32`, `tf-d32-int8`); else a path to a `.fmb` file.
fn model_blob(model: Option<&Bound<'_, PyAny>>) -> PyResult<Option<&'static [u8]>> {
    let Some(m) = model.filter(|m| !m.is_none()) else { return Ok(None) };
    if let Ok(b) = m.cast::<PyBytes>() {
        return keep_model(b.as_bytes()).map(Some);
    }
    if let Ok(name) = m.extract::<String>() {
        let (base, int8) = match name.strip_suffix("-int8") {
            Some(b) => (b, true),
            None => (name.as_str(), false),
        };
        if let Some(blob) = flowmppi_models::by_name(base, int8) {
            return Ok(Some(blob));
        }
    }
    let path: PathBuf =
        m.extract().map_err(|_| value_error("model must be None, bytes, a shipped model name or a path"))?;
    let bytes = std::fs::read(&path).map_err(|e| value_error(format!("reading model {}: {e}", path.display())))?;
    keep_model(&bytes).map_err(|e| value_error(format!("{}: {e}", path.display()))).map(Some)
}

/// `None`: the built-in default; `"default"`, `"reference"` or a TOML file's path; then each
/// override `KEY=VALUE` (a list of strings, or a dict of key → value).
fn planner_config(config: Option<&Bound<'_, PyAny>>, overrides: Option<&Bound<'_, PyAny>>) -> PyResult<PlannerConfig> {
    let mut cfg = match config.filter(|c| !c.is_none()) {
        None => PlannerConfig::builtin(),
        Some(c) => {
            let path: PathBuf =
                c.extract().map_err(|_| value_error("config must be None, \"default\", \"reference\" or a path"))?;
            PlannerConfig::from_file(&path).map_err(chain_error)?
        }
    };
    let Some(o) = overrides.filter(|o| !o.is_none()) else { return Ok(cfg) };
    let sets: Vec<String> = if let Ok(d) = o.cast::<PyDict>() {
        let mut v = Vec::new();
        for (k, val) in d.iter() {
            // Python's True/False are TOML's true/false; everything else as str() writes it.
            let value = match val.cast::<PyBool>() {
                Ok(b) => b.is_true().to_string(),
                Err(_) => val.str()?.to_string(),
            };
            v.push(format!("{}={value}", k.str()?));
        }
        v
    } else {
        o.extract().map_err(|_| value_error("overrides must be a list of \"KEY=VALUE\" strings or a dict"))?
    };
    for s in &sets {
        cfg = cfg.with_set(s).map_err(chain_error)?;
    }
    Ok(cfg)
}

// ---- Planner ------------------------------------------------------------------------------

/// `(control (2,), sequence (h, 2))`.
type ControlAndSequence<'py> = (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray2<f32>>);

/// `(starts (n, 2), goals (n, 2), desired speeds (n,))`.
type Crowd<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyArray2<f32>>, Bound<'py, PyArray1<f32>>);

struct PlannerState {
    planner: Box<dyn CorePlanner + Send>,
    last_cost: f32,
}

/// A planner of the Rust host: `Planner(name, dynamics, model, config, seed, overrides)`.
///
/// - `name`: "mppi", "cfm", "cfm-mppi" or "cfm-mppi-star".
/// - `dynamics`: "unicycle" or "double-integrator" (or "single-integrator").
/// - `model`: None (the shipped f32 mlp-h128, as the `flowmppi` command), a shipped name
///   ("mlp-h128-int8", …), a path to a `.fmb` blob, or its bytes.
/// - `config`: None (the built-in default, `configs/default.toml`), "reference", or a TOML
///   file; `overrides`: `["KEY=VALUE", …]` or `{KEY: VALUE}` on top (as `--set`).
/// - `seed`: the planner's random stream (the evaluation seeds scenario `i` with `i`).
#[pyclass(frozen, name = "Planner", module = "flowmppi")]
struct Planner {
    state: Mutex<PlannerState>,
    name: String,
    kind: RobotKind,
}

#[pymethods]
impl Planner {
    #[new]
    #[pyo3(signature = (name = "cfm-mppi-star", dynamics = "unicycle", model = None, config = None, seed = 0, overrides = None))]
    fn new(
        name: &str,
        dynamics: &str,
        model: Option<&Bound<'_, PyAny>>,
        config: Option<&Bound<'_, PyAny>>,
        seed: u64,
        overrides: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let kind = robot_kind(dynamics)?;
        let blob = model_blob(model)?;
        let cfg = planner_config(config, overrides)?;
        let robot = cfg.robot(name, kind).map_err(chain_error)?;
        let planner = planners::build_with(name, robot, seed, blob, &cfg).map_err(chain_error)?;
        Ok(Self { state: Mutex::new(PlannerState { planner, last_cost: f32::NAN }), name: name.to_owned(), kind })
    }

    /// Plans one step: `(control (2,), sequence (h, 2))`, float32, robot units. Raises
    /// `ValueError` for bad arrays and for what the core rejects (a non-finite robot state or
    /// goal); humans with a non-finite position are ignored, a non-finite velocity counts as
    /// standing still (the core's rule).
    #[pyo3(signature = (robot_state, goal, humans = None))]
    fn plan<'py>(
        &self,
        py: Python<'py>,
        robot_state: &Bound<'py, PyAny>,
        goal: &Bound<'py, PyAny>,
        humans: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<ControlAndSequence<'py>> {
        let robot = self::robot_state(robot_state)?;
        let goal = vec2(goal, "goal")?;
        let mut hs = Vec::new();
        humans_into(humans, &mut hs)?;
        // Without the GIL, so other Python threads run meanwhile. The planner's lock is taken
        // and released inside: a thread never holds it while it waits for the GIL (which a
        // thread holding the GIL and waiting for the lock would deadlock on).
        let out = py.detach(|| {
            let mut st = lock(&self.state);
            let obs = Observation { robot, goal, humans: &hs };
            let r = st.planner.plan(&obs).map(|p| (p.control, p.sequence.to_vec(), p.cost));
            if let Ok((_, _, cost)) = &r {
                st.last_cost = *cost;
            }
            r
        });
        let (control, seq, _) = out.map_err(value_error)?;
        Ok((vec2_array(py, control), seq_array(py, &seq)))
    }

    /// Starts a new episode: forgets the previous solution and history, reseeds.
    fn reset(&self, seed: u64) {
        lock(&self.state).planner.reset(seed);
    }

    /// The candidate sequences of the last step, `[(group, (h, 2) array), …]` (the CFM
    /// planners' guided samples, with their guidance block; empty for "mppi").
    fn candidates<'py>(&self, py: Python<'py>) -> Vec<(usize, Bound<'py, PyArray2<f32>>)> {
        let st = lock(&self.state);
        let mut out = Vec::new();
        st.planner.candidates(&mut |group, seq| out.push((group, seq_array(py, seq))));
        out
    }

    /// The planner's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The robot model's name.
    #[getter]
    fn dynamics(&self) -> &'static str {
        self.kind.name()
    }

    /// The cost of the last plan (NaN before the first).
    #[getter]
    fn last_cost(&self) -> f32 {
        lock(&self.state).last_cost
    }

    /// Whether a safety filter replaced the last step's control (`safety.enabled`).
    #[getter]
    fn last_step_intervened(&self) -> bool {
        lock(&self.state).planner.last_step_intervened()
    }

    /// Whether the last step sampled cold because its warm start ran into a human's
    /// prediction (`warm.restart_clearance_m`; CFM-MPPI\*'s default).
    #[getter]
    fn last_step_restarted(&self) -> bool {
        lock(&self.state).planner.last_step_restarted()
    }

    /// Whether the last step's plan was the previous one, kept as a candidate and refined
    /// again (`refine.keep_previous_plan`).
    #[getter]
    fn last_step_kept_plan(&self) -> bool {
        lock(&self.state).planner.last_step_kept_plan()
    }

    /// Whether the last step's plan was the braking plan, kept as a candidate and refined
    /// (`refine.keep_braking_plan`).
    #[getter]
    fn last_step_braking_plan(&self) -> bool {
        lock(&self.state).planner.last_step_braking_plan()
    }

    /// Whether the last step's plan was the goal plan, kept as a candidate and refined
    /// (`refine.goal_plan_speed`).
    #[getter]
    fn last_step_goal_plan(&self) -> bool {
        lock(&self.state).planner.last_step_goal_plan()
    }

    /// Whether the goal hold braked at the goal instead of the last step's plan (`goal_hold`).
    #[getter]
    fn last_step_held_goal(&self) -> bool {
        lock(&self.state).planner.last_step_held_goal()
    }

    fn __repr__(&self) -> String {
        format!("Planner({:?}, dynamics={:?})", self.name, self.kind.name())
    }
}

// ---- Robot --------------------------------------------------------------------------------

/// A robot model: `Robot("unicycle")` or `Robot("double-integrator")`; steps of 0.1 s.
#[pyclass(frozen, name = "Robot", module = "flowmppi")]
struct Robot {
    robot: CoreRobot,
}

#[pymethods]
impl Robot {
    #[new]
    #[pyo3(signature = (dynamics = "unicycle"))]
    fn new(dynamics: &str) -> PyResult<Self> {
        Ok(Self { robot: robot_kind(dynamics)?.model() })
    }

    /// The state after one step of `control` (clamped to the limits; a non-finite control stops).
    fn step<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        control: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let s = robot_state(state)?;
        let u = vec2(control, "control")?;
        Ok(state_array(py, &self.robot.step(&s, u)))
    }

    /// The control that brakes hardest from `state` (what the evaluation executes when a
    /// planner fails).
    fn brake<'py>(&self, py: Python<'py>, state: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f32>>> {
        Ok(vec2_array(py, self.robot.brake(&robot_state(state)?)))
    }

    /// The states `(n, 5)` after each of the `n` controls `(n, 2)`, from `state`.
    fn rollout<'py>(
        &self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        controls: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let s = robot_state(state)?;
        let a = f32_array(controls, "controls")?;
        let shape = a.shape().to_vec();
        let n = match shape.as_slice() {
            [n, 2] => *n,
            [0] => 0,
            _ => return Err(value_error(format!("controls must have shape (n, 2), got {shape:?}"))),
        };
        let v = a.as_array();
        let us: Vec<Vec2> = (0..n).map(|i| Vec2::new(v[[i, 0]], v[[i, 1]])).collect();
        let mut states = vec![s; n];
        self.robot.rollout(&s, &us, &mut states).map_err(value_error)?;
        Ok(states_array(py, &states))
    }

    /// The robot model's name.
    #[getter]
    fn dynamics(&self) -> &'static str {
        self.robot.kind().name()
    }
}

// ---- Environment and Suite -----------------------------------------------------------------

struct EnvState {
    env: Box<dyn HostEnvironment>,
    buf: Vec<Human>,
}

/// A crowd the robot moves through, stepped in lock-step with it (0.1 s per step):
/// `Environment("sfm", scenario=i)` (social-force crowd, seeded by `i`), `"sfm-noisy"`
/// (σ = 0.05 m noise on observed positions), or `Environment("ucy", i, suite=Suite(path))`
/// for a replay suite (also "sdd", "replay").
#[pyclass(frozen, name = "Environment", module = "flowmppi")]
struct Environment {
    state: Mutex<EnvState>,
    name: String,
    scenario: usize,
    goal: Vec2,
    start: RobotState,
    steps: usize,
}

fn env_source(name: &str, suite: Option<&Bound<'_, PyAny>>) -> PyResult<EnvSource> {
    let kind = EnvKind::from_str(name, true).map_err(|_| {
        value_error(format!("unknown environment {name:?}; known: sfm, sfm-noisy, sfm-far, ucy, sdd, replay"))
    })?;
    match kind {
        EnvKind::Sfm => Ok(EnvSource::Sfm { name: kind.name(), params: SfmParams::default() }),
        EnvKind::SfmNoisy => Ok(EnvSource::Sfm { name: kind.name(), params: SfmParams::noisy() }),
        EnvKind::SfmFar => Ok(EnvSource::SfmFar),
        EnvKind::Ucy | EnvKind::Sdd | EnvKind::Replay => {
            let s = suite.filter(|s| !s.is_none()).ok_or_else(|| {
                value_error(format!("environment {name:?} needs suite= (a Suite or a suite file's path)"))
            })?;
            let suite = match s.cast::<Suite>() {
                Ok(s) => s.get().suite.clone(),
                Err(_) => Suite::new(s.extract().map_err(|_| value_error("suite must be a Suite or a path"))?)?.suite,
            };
            Ok(EnvSource::Replay { name: kind.name(), suite, velocity_window: 1 })
        }
    }
}

impl Environment {
    fn from_source(source: &EnvSource, scenario: usize) -> PyResult<Self> {
        let env = source.build(scenario).map_err(chain_error)?;
        Ok(Self {
            goal: env.goal(),
            start: env.robot_start(),
            steps: env.steps(),
            state: Mutex::new(EnvState { env, buf: Vec::new() }),
            name: source.name().to_owned(),
            scenario,
        })
    }
}

#[pymethods]
impl Environment {
    #[new]
    #[pyo3(signature = (name = "sfm", scenario = 0, suite = None))]
    fn new(name: &str, scenario: usize, suite: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Self::from_source(&env_source(name, suite)?, scenario)
    }

    /// The robot's start state `(5,)` (at rest).
    fn robot_start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        state_array(py, &self.start)
    }

    /// The robot's goal `(2,)`, m.
    #[getter]
    fn goal<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        vec2_array(py, self.goal)
    }

    /// Steps of the episode (80).
    #[getter]
    fn steps(&self) -> usize {
        self.steps
    }

    /// The environment's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// The scenario index.
    #[getter]
    fn scenario(&self) -> usize {
        self.scenario
    }

    /// The humans' true state now, `(n, 4)`.
    fn humans<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        humans_array(py, lock(&self.state).env.humans())
    }

    /// What the planner observes now, `(n, 4)` (noisy positions in "sfm-noisy"; call it once
    /// per step, as the evaluation does: the noise stream advances with each call).
    fn observe<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let mut guard = lock(&self.state);
        let st = &mut *guard;
        st.env.observe(&mut st.buf);
        humans_array(py, &st.buf)
    }

    /// Moves the humans one step; `robot_state` is where the robot is after its own step.
    fn step(&self, robot_state: &Bound<'_, PyAny>) -> PyResult<()> {
        let s = self::robot_state(robot_state)?;
        lock(&self.state).env.step(&s);
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("Environment({:?}, scenario={})", self.name, self.scenario)
    }
}

/// A replay suite: `Suite(path)` reads a suite file (`flowmppi data build-suite`);
/// `Suite.from_sgan(path)` builds the 300-scenario suite of a Social-GAN file by the suite rule.
#[pyclass(frozen, name = "Suite", module = "flowmppi")]
struct Suite {
    suite: Arc<HostSuite>,
}

#[pymethods]
impl Suite {
    #[new]
    fn new(path: PathBuf) -> PyResult<Self> {
        let s = suite::read_suite(&path)
            .with_context(|| format!("reading suite {}", path.display()))
            .map_err(chain_error)?;
        Ok(Self { suite: Arc::new(s) })
    }

    /// The suite of a Social-GAN-format trajectory file, as `flowmppi eval --env replay --data`.
    #[staticmethod]
    fn from_sgan(path: PathBuf) -> PyResult<Self> {
        let s = suite::build_suite_from_sgan_file(&path, suite::SUITE_SIZE, &suite::SuiteRule::default())
            .map_err(chain_error)?;
        Ok(Self { suite: Arc::new(s) })
    }

    /// The environment of scenario `i` (`name`: the environment name results carry).
    #[pyo3(signature = (i, name = "replay"))]
    fn env(&self, i: usize, name: &str) -> PyResult<Environment> {
        let kind = EnvKind::from_str(name, true).map_err(|_| value_error(format!("unknown environment {name:?}")))?;
        Environment::from_source(
            &EnvSource::Replay { name: kind.name(), suite: self.suite.clone(), velocity_window: 1 },
            i,
        )
    }

    /// The suite's name.
    #[getter]
    fn name(&self) -> &str {
        &self.suite.name
    }

    fn __len__(&self) -> usize {
        self.suite.len()
    }

    /// What scenario `i` is: source, robot agent, start, heading, goal, number of agents.
    fn scenario<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyDict>> {
        let s =
            self.suite.scenarios.get(i).ok_or_else(|| value_error(format!("scenario {i} of {}", self.suite.len())))?;
        let d = PyDict::new(py);
        d.set_item("source", &s.source)?;
        d.set_item("robot_id", s.robot_id)?;
        d.set_item("start", s.start.to_vec())?;
        d.set_item("heading", s.heading)?;
        d.set_item("goal", s.goal.to_vec())?;
        d.set_item("agents", s.agents.len())?;
        Ok(d)
    }
}

// ---- Metrics ------------------------------------------------------------------------------

/// The evaluation's metrics of one episode, accumulated step by step (what
/// `flowmppi eval` writes per scenario): `Metrics(scenario, start)`, then per step
/// `record_plan(ms, failed)` and `record_instant(k + 1, robot_pos, true_humans)`, then
/// `finish(goal) -> dict`.
#[pyclass(frozen, name = "Metrics", module = "flowmppi")]
struct Metrics {
    acc: Mutex<Option<MetricsAccumulator>>,
}

fn metrics_dict<'py>(py: Python<'py>, m: &EpisodeMetrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("scenario", m.scenario)?;
    d.set_item("steps", m.steps)?;
    d.set_item("collision", m.collision)?;
    d.set_item("first_collision_step", m.first_collision_step)?;
    d.set_item("collision_steps", m.collision_steps)?;
    d.set_item("reach_m", m.reach_m)?;
    d.set_item("min_dist_m", m.min_dist_m)?;
    d.set_item("path_len_m", m.path_len_m)?;
    d.set_item("step_ms", PyList::new(py, &m.step_ms)?)?;
    d.set_item("step_ms_median", m.step_ms_median)?;
    d.set_item("step_ms_p99", m.step_ms_p99)?;
    d.set_item("step_ms_max", m.step_ms_max)?;
    d.set_item("deadline_misses", m.deadline_misses)?;
    d.set_item("planner_errors", m.planner_errors)?;
    d.set_item("safety_interventions", m.safety_interventions)?;
    d.set_item("anytime_cuts", m.anytime_cuts)?;
    Ok(d)
}

impl Metrics {
    fn with<T>(&self, f: impl FnOnce(&mut MetricsAccumulator) -> T) -> PyResult<T> {
        let mut acc = lock(&self.acc);
        acc.as_mut().map(f).ok_or_else(|| value_error("this episode's metrics are already finished"))
    }
}

#[pymethods]
impl Metrics {
    #[new]
    #[pyo3(signature = (scenario, start, collision_radius = COLLISION_RADIUS, deadline_ms = DEFAULT_DEADLINE_MS))]
    fn new(scenario: usize, start: &Bound<'_, PyAny>, collision_radius: f32, deadline_ms: f64) -> PyResult<Self> {
        let start = vec2(start, "start")?;
        Ok(Self { acc: Mutex::new(Some(MetricsAccumulator::new(scenario, start, collision_radius, deadline_ms))) })
    }

    /// One `plan` call: its wall-clock time (ms) and whether it failed.
    fn record_plan(&self, ms: f64, failed: bool) -> PyResult<()> {
        self.with(|a| a.record_plan(ms, failed))
    }

    /// A safety filter replaced the planner's control at this step.
    fn record_intervention(&self) -> PyResult<()> {
        self.with(|a| a.record_intervention())
    }

    /// Instant `step` (time `step·0.1 s`): the robot centre `(2,)` and the true humans `(n, 4)`.
    fn record_instant(&self, step: usize, robot_pos: &Bound<'_, PyAny>, humans: &Bound<'_, PyAny>) -> PyResult<()> {
        let p = vec2(robot_pos, "robot_pos")?;
        let mut hs = Vec::new();
        humans_into(Some(humans), &mut hs)?;
        self.with(|a| a.record_instant(step, p, &hs))
    }

    /// Ends the episode at `goal` `(2,)` and returns its metrics.
    fn finish<'py>(&self, py: Python<'py>, goal: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let g = vec2(goal, "goal")?;
        let acc = lock(&self.acc).take().ok_or_else(|| value_error("this episode's metrics are already finished"))?;
        metrics_dict(py, &acc.finish(g))
    }
}

// ---- functions ------------------------------------------------------------------------------

/// One closed-loop episode run by the Rust evaluation itself (`eval::runner::run_episode`, as
/// `flowmppi eval` runs scenario `scenario`; the planner seed is the scenario index unless
/// `seed` is given). Returns a dict: `controls (T, 2)`, `robot (T+1, 5)`, `humans` (T+1 arrays
/// `(n, 4)`, the truth), `observed` (T arrays), `goal (2,)`, `metrics` (dict).
#[pyfunction]
#[pyo3(signature = (planner = "cfm-mppi-star", dynamics = "unicycle", env = "sfm", scenario = 0, config = None,
    model = None, overrides = None, suite = None, seed = None, max_steps = None, deadline_ms = DEFAULT_DEADLINE_MS))]
#[allow(clippy::too_many_arguments)]
fn eval_episode<'py>(
    py: Python<'py>,
    planner: &str,
    dynamics: &str,
    env: &str,
    scenario: usize,
    config: Option<&Bound<'py, PyAny>>,
    model: Option<&Bound<'py, PyAny>>,
    overrides: Option<&Bound<'py, PyAny>>,
    suite: Option<&Bound<'py, PyAny>>,
    seed: Option<u64>,
    max_steps: Option<usize>,
    deadline_ms: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = robot_kind(dynamics)?;
    let blob = model_blob(model)?;
    let cfg = planner_config(config, overrides)?;
    let source = env_source(env, suite)?;
    let seed = seed.unwrap_or(scenario as u64);
    let name = planner.to_owned();
    let run = || -> anyhow::Result<_> {
        let mut e = source.build(scenario)?;
        let robot = cfg.robot(&name, kind)?;
        let mut p = planners::build_with(&name, robot, seed, blob, &cfg)?;
        let ec = EpisodeConfig {
            deadline_ms,
            record: Record { trajectory: true, plan_steps: Vec::new() },
            max_steps,
            ..EpisodeConfig::default()
        };
        Ok(run_episode(scenario, e.as_mut(), robot, p.as_mut(), &ec, None))
    };
    // On a thread of the evaluation's stack size, without the GIL.
    let episode = py
        .detach(|| {
            std::thread::scope(|s| {
                std::thread::Builder::new()
                    .stack_size(WORKER_STACK_BYTES)
                    .spawn_scoped(s, run)
                    .map_err(anyhow::Error::from)
                    .and_then(|h| h.join().map_err(|_| anyhow::anyhow!("the episode panicked"))?)
            })
        })
        .map_err(chain_error)?;
    let t = episode.trajectory.ok_or_else(|| value_error("the episode driver recorded no trajectory"))?;
    let d = PyDict::new(py);
    d.set_item("controls", seq_array(py, &t.controls))?;
    d.set_item("robot", states_array(py, &t.robot))?;
    d.set_item("humans", t.humans.iter().map(|h| humans_array(py, h)).collect::<Vec<_>>())?;
    d.set_item("observed", t.observed.iter().map(|h| humans_array(py, h)).collect::<Vec<_>>())?;
    d.set_item("goal", vec2_array(py, t.goal))?;
    d.set_item("metrics", metrics_dict(py, &episode.metrics)?)?;
    Ok(d)
}

/// Seconds of each of `repeats` calls of `planner.plan` timed inside Rust (no Python in the
/// loop), each after `planner.reset(seed)` (so every call plans the same first step); for
/// the binding-overhead benchmark.
#[pyfunction]
#[pyo3(signature = (planner, robot_state, goal, humans = None, repeats = 100, seed = 0))]
fn time_plan(
    py: Python<'_>,
    planner: &Bound<'_, Planner>,
    robot_state: &Bound<'_, PyAny>,
    goal: &Bound<'_, PyAny>,
    humans: Option<&Bound<'_, PyAny>>,
    repeats: usize,
    seed: u64,
) -> PyResult<Vec<f64>> {
    let robot = self::robot_state(robot_state)?;
    let goal = vec2(goal, "goal")?;
    let mut hs = Vec::new();
    humans_into(humans, &mut hs)?;
    let state = &planner.get().state;
    py.detach(|| {
        let mut st = lock(state);
        let obs = Observation { robot, goal, humans: &hs };
        let mut out = Vec::with_capacity(repeats);
        for _ in 0..repeats {
            st.planner.reset(seed);
            let t0 = Instant::now();
            let r = st.planner.plan(&obs).map(|plan| plan.cost);
            out.push(t0.elapsed().as_secs_f64());
            r?;
        }
        Ok(out)
    })
    .map_err(|e: flowmppi_core::Error| value_error(e))
}

/// The crowd of social-force scenario `scenario` as `(start, goal, desired speed)` per human
/// (`(n, 2)`, `(n, 2)`, `(n,)`), for plots.
#[pyfunction]
#[pyo3(signature = (scenario, noisy = false))]
fn sfm_crowd<'py>(py: Python<'py>, scenario: u64, noisy: bool) -> PyResult<Crowd<'py>> {
    let params = if noisy { SfmParams::noisy() } else { SfmParams::default() };
    let env = SocialForceEnv::new(params, scenario).map_err(chain_error)?;
    let starts: Vec<Vec2> = env.humans().iter().map(|h| h.pos).collect();
    Ok((seq_array(py, &starts), seq_array(py, &env.human_goals()), PyArray1::from_vec(py, env.desired_speeds())))
}

/// The extension module of `flowmppi`.
#[pymodule(name = "_native")]
fn native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Planner>()?;
    m.add_class::<Robot>()?;
    m.add_class::<Environment>()?;
    m.add_class::<Suite>()?;
    m.add_class::<Metrics>()?;
    m.add_function(wrap_pyfunction!(eval_episode, m)?)?;
    m.add_function(wrap_pyfunction!(time_plan, m)?)?;
    m.add_function(wrap_pyfunction!(sfm_crowd, m)?)?;
    m.add("PLANNERS", planners::NAMES.to_vec())?;
    m.add("DT", flowmppi_core::DT)?;
    m.add("HORIZON", flowmppi_core::HORIZON)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
