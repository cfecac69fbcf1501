//! # flowmppi-capi: the C API of flowmppi
//!
//! The planners of `flowmppi-core` behind opaque handles, for firmware and other C callers.
//! The header `capi/include/flowmppi.h` is generated from this file by cbindgen
//! (`tests/header.rs` checks that it is up to date).
//!
//! ## Life of a planner
//! ```c
//! FmConfig cfg = { .planner = FM_PLANNER_KIND_CFM_MPPI_STAR, .size = FM_SIZE_MCU,
//!                  .dynamics = FM_DYNAMICS_UNICYCLE, .mppi_samples = 0, .seed = 7 };
//! size_t need = fm_planner_size(&cfg);          // bytes of storage, 0 for a bad config
//! static uint8_t storage[256 * 1024] __attribute__((aligned(FM_STORAGE_ALIGN)));
//! FmPlanner *p = NULL;
//! FmError e = fm_planner_init(storage, sizeof storage, &cfg, NULL, 0, &p); // NULL: shipped model
//! FmVec2 seq[FM_HORIZON];
//! FmPlan plan;
//! e = fm_planner_plan(p, &obs, &plan, seq, FM_HORIZON);  // once per control period (0.1 s)
//! fm_planner_reset(p, 8);                                 // a new episode
//! fm_planner_deinit(p);                                   // the storage may be reused
//! ```
//!
//! ## On a robot
//! The fields left zero above give the firmware's configuration: the paper's 8 s episode,
//! whose horizon shrinks to 1 step at the 80th call. A robot sets `.horizon =
//! FM_HORIZON_RECEDING`, and may add the goal hold (`.goal_hold_radius_m = 0.05f`: brake and
//! stand at the goal instead of dithering around it), the safety filter (`.safety_filter =
//! 1`) and, for the double integrator, a top speed (`.max_speed_mps = 2.0f`). The hold and the
//! filter are the core's stages, kept beside the planner in the caller's storage; `FmPlan`'s
//! `flags` say when one of them replaced the plan.
//!
//! ## Rules
//! - Nothing here allocates: the planner lives in the caller's storage, the observation's
//!   humans are read in place, the plan is copied into the caller's buffers. Hosted builds
//!   also offer `fm_planner_new`/`fm_planner_free`, which allocate once, at creation.
//! - Every pointer is checked for NULL and alignment, every size and enum value for range;
//!   bad input returns an [`FmError`], never undefined behaviour that the checks can see.
//!   A pointer that is not NULL must still point at valid memory of the stated size.
//! - A model blob is borrowed, not copied: it must stay valid and unchanged until the planner
//!   is de-initialised or freed.
//! - A handle is not thread-safe: one call at a time per planner.
//! - The configuration is the one the firmware ships at each of two sizes ([`FmSize`];
//!   `firmware/src/config.rs`, `firmware/src/cfm_config.rs`): at the MCU size the
//!   microcontroller configuration (`CfmPlannerConfig::mcu`, `MppiPlannerConfig::mcu`, the
//!   host's `configs/mcu.toml`), at the paper size the tuned default
//!   (`CfmPlannerConfig::tuned`, `MppiPlannerConfig::tuned`, the host's built-in default).
//!   Same bits as the firmware and the Rust host for the same observations and seed.
#![no_std]
#![warn(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]

#[cfg(not(target_os = "none"))]
extern crate std;

use core::ffi::{c_char, c_void};
use core::mem::{MaybeUninit, align_of, offset_of, size_of};
use flowmppi_core::{
    Error, Human, Observation, Planner, Robot, RobotKind, RobotState, Vec2,
    goal_hold::{GoalHoldConfig, GoalHoldStage},
    planner::{CfmPlannerConfig, MppiPlanner, MppiPlannerConfig, Refinement},
    prior::Field,
    refine::mppi::HorizonMode,
    safety::{SafetyConfig, SafetyFilter, SafetyFilterStage},
};

/// Steps of the longest plan (8 s at 0.1 s per step): a sequence buffer of this many
/// [`FmVec2`] always holds the whole plan.
pub const FM_HORIZON: usize = 80;

/// Control period, seconds: call `fm_planner_plan` once per period.
pub const FM_DT: f32 = 0.1;

/// Storage aligned to this many bytes suits every planner (`fm_planner_align` gives the exact
/// alignment of one configuration).
pub const FM_STORAGE_ALIGN: usize = 16;

/// Most humans an MCU-size planner considers (the nearest ones; any number may be observed).
pub const FM_MCU_HUMANS: usize = 16;

/// Most humans a paper-size planner considers.
pub const FM_PAPER_HUMANS: usize = 32;

const _: () = assert!(FM_HORIZON == flowmppi_core::HORIZON);
const _: () = assert!(FM_DT == flowmppi_core::DT);

/// What a call did: [`FmError::Ok`] (0) or why it refused or failed. The core's errors
/// (`flowmppi_core::Error`) map one to one onto the values from 6 on.
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmError {
    /// Success.
    Ok = 0,
    /// A pointer that must not be NULL was NULL.
    NullPointer = 1,
    /// A pointer is not aligned for its type (storage: see `fm_planner_align`).
    Misaligned = 2,
    /// The storage is smaller than `fm_planner_size` says.
    StorageTooSmall = 3,
    /// The handle is not an initialised planner (never initialised, de-initialised or freed).
    InvalidHandle = 4,
    /// A configuration field holds an unknown value, or a count is absurdly large.
    InvalidArgument = 5,
    /// The robot state holds a NaN or an infinity (core: `InvalidRobotState`).
    InvalidRobotState = 6,
    /// The goal holds a NaN or an infinity (core: `InvalidGoal`).
    InvalidGoal = 7,
    /// A buffer inside the planner is too small for the model (core: `BufferTooSmall`).
    BufferTooSmall = 8,
    /// An empty sequence was given (core: `EmptySequence`).
    EmptySequence = 9,
    /// A configuration value is out of range (core: `InvalidConfig`).
    InvalidConfig = 10,
    /// An input holds a NaN or an infinity (core: `NonFiniteInput`).
    NonFiniteInput = 11,
    /// The model blob is truncated, corrupt or of another version (core: `InvalidModel`).
    InvalidModel = 12,
    /// An invariant of the planner itself failed (core: `Internal`), or the library panicked
    /// (hosted builds catch it at the boundary). A bug: please report it. Reset or
    /// re-initialise the planner before using it again.
    Internal = 13,
    /// `fm_planner_new` could not allocate the planner's storage.
    OutOfMemory = 14,
}

impl From<Error> for FmError {
    fn from(e: Error) -> Self {
        match e {
            Error::InvalidRobotState => FmError::InvalidRobotState,
            Error::InvalidGoal => FmError::InvalidGoal,
            Error::BufferTooSmall => FmError::BufferTooSmall,
            Error::EmptySequence => FmError::EmptySequence,
            Error::InvalidConfig(_) => FmError::InvalidConfig,
            Error::NonFiniteInput => FmError::NonFiniteInput,
            Error::InvalidModel(_) => FmError::InvalidModel,
            // The planners cap every sequence at the field's max_len: through this API a
            // too-long sequence can only be a bug.
            Error::SequenceTooLong | Error::Internal => FmError::Internal,
        }
    }
}

impl FmError {
    /// The message, NUL-terminated; the core's own words for its errors.
    const fn message(self) -> &'static core::ffi::CStr {
        match self {
            FmError::Ok => c"ok",
            FmError::NullPointer => c"a required pointer is NULL",
            FmError::Misaligned => c"a pointer is not aligned for its type",
            FmError::StorageTooSmall => c"storage is smaller than fm_planner_size",
            FmError::InvalidHandle => c"not an initialised planner",
            FmError::InvalidArgument => c"unknown configuration value or count out of range",
            FmError::InvalidRobotState => c"robot state is not finite",
            FmError::InvalidGoal => c"goal is not finite",
            FmError::BufferTooSmall => c"buffer too small",
            FmError::EmptySequence => c"empty sequence",
            FmError::InvalidConfig => c"invalid configuration",
            FmError::NonFiniteInput => c"input is not finite",
            FmError::InvalidModel => c"invalid model blob",
            FmError::Internal => c"internal error (caught panic)",
            FmError::OutOfMemory => c"out of memory",
        }
    }
}

/// Which planner ([`FmConfig::planner`]).
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmPlannerKind {
    /// "mppi": Gaussian MPPI around the previous solution (the paper's baseline).
    Mppi = 0,
    /// "cfm": the cheapest guided flow-matching sample.
    Cfm = 1,
    /// "cfm-mppi": one MPPI update over all guided samples.
    CfmMppi = 2,
    /// "cfm-mppi-star": mode-selective MPPI on the best samples (the released method).
    CfmMppiStar = 3,
}

/// Which size ([`FmConfig::size`]): the firmware's two configurations.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmSize {
    /// For a Cortex-M7 budget: the 16 nearest humans; MPPI with 160 samples; CFM with
    /// S = 40 guided samples, 4 cold and 3 warm flow steps, K* = 4 modes, 32 MPPI samples
    /// per mode, 8 Ki floats of field scratch ("mppi-mcu", "cfm-mcu"); the tuned weights.
    Mcu = 0,
    /// The paper's: 32 humans; MPPI with 2000 samples; CFM with S = 200, K* = 10, 200 per mode,
    /// 32 Ki floats of scratch ("mppi-paper", "cfm-paper"); the tuned weights.
    Paper = 1,
}

/// Which robot model ([`FmConfig::dynamics`]). Controls are in the model's own units.
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmDynamics {
    /// `(x, y, θ)` with controls `(v, ω)`: m/s and rad/s, each within ±2.
    Unicycle = 0,
    /// `(p, v)` with controls `a = (a_x, a_y)`, m/s², each within ±2.
    DoubleIntegrator = 1,
    /// `p += u·dt` with controls `u = (v_x, v_y)`, m/s, each within ±2.
    SingleIntegrator = 2,
}

/// How far each plan looks ahead ([`FmConfig::horizon`]).
#[repr(u32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmHorizon {
    /// The paper's 8 s episode: the plan of call `t` (counted from init or the last
    /// `fm_planner_reset`) has `80 − t` steps, and 1 step from call 80 on. For replaying the
    /// paper's protocol, not for a robot that drives longer than 8 s.
    Episode = 0,
    /// The longest plan at every call, however long the robot drives: what a robot wants.
    /// [`FM_HORIZON`] steps (8 s) for "mppi"; for the CFM planners 80 less the velocity
    /// history their model sees beside the plan (up to 10 steps: 7 s from the 11th call on).
    Receding = 1,
}

/// [`FmPlan::flags`]: the goal hold ([`FmConfig::goal_hold_radius_m`]) replaced the plan with
/// the brake and the braking sequence.
pub const FM_PLAN_HELD_GOAL: u32 = 1;

/// [`FmPlan::flags`]: the safety filter ([`FmConfig::safety_filter`]) replaced the planned
/// control.
pub const FM_PLAN_SAFETY_INTERVENED: u32 = 2;

/// A 2-D vector: metres (positions), m/s (velocities) or the robot's control units.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FmVec2 {
    /// x component.
    pub x: f32,
    /// y component.
    pub y: f32,
}

/// The robot's state, world frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FmRobotState {
    /// Position of the robot centre, m.
    pub pos: FmVec2,
    /// Heading, rad (the unicycle's; ignored by the integrators).
    pub heading: f32,
    /// Velocity, m/s.
    pub vel: FmVec2,
}

/// One observed human, world frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FmHuman {
    /// Position, m.
    pub pos: FmVec2,
    /// Velocity, m/s.
    pub vel: FmVec2,
}

/// One observation: the robot, its goal and the humans around it, world frame.
///
/// The humans are read in place (not copied); any number may be given, the planner keeps the
/// nearest [`FM_MCU_HUMANS`] or [`FM_PAPER_HUMANS`]. A human whose position is not finite is
/// ignored, one whose velocity is not finite is taken as standing still (the core's rule).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct FmObservation {
    /// The robot's current state.
    pub robot: FmRobotState,
    /// The goal position, m.
    pub goal: FmVec2,
    /// `human_count` humans (may be NULL when `human_count` is 0).
    pub humans: *const FmHuman,
    /// Number of humans.
    pub human_count: usize,
}

/// The result of one planning step.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FmPlan {
    /// The control to execute now, in the robot model's units ([`FmDynamics`]), within its
    /// limits.
    pub control: FmVec2,
    /// The cost of the planned sequence under the planner's cost (lower is better).
    pub cost: f32,
    /// Steps of the whole planned sequence (1 to [`FM_HORIZON`]; the horizon shrinks towards
    /// the episode's end with [`FmHorizon::Episode`]). The first `min(sequence_len,
    /// sequence_capacity)` were copied.
    pub sequence_len: usize,
    /// What replaced the planner's own plan this step: [`FM_PLAN_HELD_GOAL`],
    /// [`FM_PLAN_SAFETY_INTERVENED`], or 0 for neither.
    pub flags: u32,
}

/// How to build a planner. All zeros is valid: "mppi", MCU size, unicycle, default samples,
/// seed 0, the paper's 8 s episode horizon, no goal hold, no safety filter, no top speed (the
/// firmware's configurations). A robot wants [`FmHorizon::Receding`], and may want the goal
/// hold, the safety filter and, on the double integrator, a top speed: the host's
/// `configs/robot.toml` and README's "On a robot" say what each does, with measurements.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FmConfig {
    /// An [`FmPlannerKind`] value.
    pub planner: u32,
    /// An [`FmSize`] value.
    pub size: u32,
    /// An [`FmDynamics`] value.
    pub dynamics: u32,
    /// MPPI samples: of the whole update for "mppi", per refined mode for "cfm-mppi-star";
    /// unused by "cfm" and "cfm-mppi". 0 takes the size's value (MCU: 160 and 16, paper: 2000
    /// and 200).
    pub mppi_samples: u32,
    /// Seed of the planner's random numbers: the same seed and observations give the same bits.
    pub seed: u64,
    /// An [`FmHorizon`] value.
    pub horizon: u32,
    /// The goal hold (`flowmppi_core::goal_hold`), m: once braking would bring the robot's
    /// centre to rest within this distance of the goal and braking and standing stay 0.6 m
    /// clear of every human's constant-velocity prediction for 2 s, the robot brakes and
    /// stands. 0 is off; `configs/robot.toml` uses 0.05. Negative or not finite:
    /// [`FmError::InvalidConfig`].
    pub goal_hold_radius_m: f32,
    /// 1 puts the safety filter (`flowmppi_core::safety`, its default settings: 0.55 m from
    /// every predicted human over 1 s) after the planner (and after the goal hold); 0 is off.
    /// Other values: [`FmError::InvalidArgument`].
    pub safety_filter: u32,
    /// Top speed of the double integrator, m/s (its controls are accelerations, so without
    /// one it can speed up without end on a long walk). 0 or +∞ is no limit, the reference's
    /// model. Negative or NaN, or non-zero for another robot: [`FmError::InvalidConfig`].
    pub max_speed_mps: f32,
}

/// A planner, opaque: created by `fm_planner_init` (or `fm_planner_new`), used through its
/// pointer only.
pub struct FmPlanner {
    _private: [u8; 0],
}

// ---- the four planner types, as the firmware builds them --------------------------------

// The core's named configurations (the firmware uses the same types).
type MppiMcu = flowmppi_core::planner::MppiMcu;
type MppiPaper = flowmppi_core::planner::MppiPaper;
type CfmMcu = flowmppi_core::planner::CfmMcu<'static>;
type CfmPaper = flowmppi_core::planner::CfmPaper<'static>;
// The C constants name the same humans capacities.
const _: fn(MppiPlanner<FM_MCU_HUMANS, { flowmppi_core::HORIZON }>) -> MppiMcu = |p| p;
const _: fn(MppiPlanner<FM_PAPER_HUMANS, { flowmppi_core::HORIZON }>) -> MppiPaper = |p| p;

/// `"FMPL"`: the first word of an initialised planner's storage.
const MAGIC: u32 = u32::from_le_bytes(*b"FMPL");

/// Which of the four planner types a storage holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
enum Variant {
    MppiMcu = 1,
    MppiPaper = 2,
    CfmMcu = 3,
    CfmPaper = 4,
}

impl Variant {
    fn from_u32(v: u32) -> Option<Self> {
        match v {
            1 => Some(Variant::MppiMcu),
            2 => Some(Variant::MppiPaper),
            3 => Some(Variant::CfmMcu),
            4 => Some(Variant::CfmPaper),
            _ => None,
        }
    }

    const fn size(self) -> usize {
        match self {
            Variant::MppiMcu => size_of::<Slot<MppiMcu>>(),
            Variant::MppiPaper => size_of::<Slot<MppiPaper>>(),
            Variant::CfmMcu => size_of::<Slot<CfmMcu>>(),
            Variant::CfmPaper => size_of::<Slot<CfmPaper>>(),
        }
    }

    const fn align(self) -> usize {
        match self {
            Variant::MppiMcu => align_of::<Slot<MppiMcu>>(),
            Variant::MppiPaper => align_of::<Slot<MppiPaper>>(),
            Variant::CfmMcu => align_of::<Slot<CfmMcu>>(),
            Variant::CfmPaper => align_of::<Slot<CfmPaper>>(),
        }
    }
}

const _: () = {
    let all = [Variant::MppiMcu, Variant::MppiPaper, Variant::CfmMcu, Variant::CfmPaper];
    let mut i = 0;
    while i < all.len() {
        assert!(all[i].align() <= FM_STORAGE_ALIGN);
        i += 1;
    }
};

/// Where a planner's storage came from: the caller's ([`fm_planner_init`]) or the heap
/// (`fm_planner_new`), so that each is ended only by its own function.
const ORIGIN_CALLER: u32 = 0;
#[cfg(not(target_os = "none"))]
const ORIGIN_HEAP: u32 = 1;

/// The start of every planner's storage (a prefix of each [`Slot`], `repr(C)`).
#[repr(C)]
#[derive(Clone, Copy)]
struct Header {
    magic: u32,
    variant: u32,
    origin: u32,
}

impl Header {
    const NONE: Self = Self { magic: 0, variant: 0, origin: ORIGIN_CALLER };
}

/// What the storage of a planner holds: the planner, and the stages that run after it (off
/// unless configured; they pass the plan on bit for bit then).
#[repr(C)]
struct Slot<P> {
    header: Header,
    planner: P,
    hold: GoalHoldStage<FM_HORIZON>,
    safety: SafetyFilterStage<FM_HORIZON>,
}

/// A planner's parts, borrowed from its storage.
struct Parts<'a> {
    planner: &'a mut dyn Planner,
    hold: &'a mut GoalHoldStage<FM_HORIZON>,
    safety: &'a mut SafetyFilterStage<FM_HORIZON>,
}

impl<'a, P: Planner> From<&'a mut Slot<P>> for Parts<'a> {
    fn from(s: &'a mut Slot<P>) -> Self {
        Parts { planner: &mut s.planner, hold: &mut s.hold, safety: &mut s.safety }
    }
}

/// A validated configuration.
#[derive(Debug, Clone, Copy)]
struct Parsed {
    planner: FmPlannerKind,
    size: FmSize,
    kind: RobotKind,
    samples: Option<usize>,
    seed: u64,
    horizon: HorizonMode,
    hold: GoalHoldConfig,
    safety: SafetyConfig,
    /// The double integrator's top speed, m/s (+∞: none).
    max_speed: f32,
}

impl Parsed {
    fn new(c: &FmConfig) -> Result<Self, FmError> {
        let planner = match c.planner {
            0 => FmPlannerKind::Mppi,
            1 => FmPlannerKind::Cfm,
            2 => FmPlannerKind::CfmMppi,
            3 => FmPlannerKind::CfmMppiStar,
            _ => return Err(FmError::InvalidArgument),
        };
        let size = match c.size {
            0 => FmSize::Mcu,
            1 => FmSize::Paper,
            _ => return Err(FmError::InvalidArgument),
        };
        let kind = match c.dynamics {
            0 => RobotKind::Unicycle,
            1 => RobotKind::DoubleIntegrator,
            2 => RobotKind::SingleIntegrator,
            _ => return Err(FmError::InvalidArgument),
        };
        let samples = (c.mppi_samples != 0).then_some(c.mppi_samples as usize);
        let horizon = match c.horizon {
            0 => HorizonMode::Shrinking { episode_steps: flowmppi_core::HORIZON },
            1 => HorizonMode::Receding,
            _ => return Err(FmError::InvalidArgument),
        };
        let hold = GoalHoldConfig { radius_m: c.goal_hold_radius_m, ..GoalHoldConfig::default() };
        hold.validate().map_err(|_| FmError::InvalidConfig)?;
        let safety = match c.safety_filter {
            0 => SafetyConfig::default(),
            1 => SafetyConfig { enabled: true, ..SafetyConfig::default() },
            _ => return Err(FmError::InvalidArgument),
        };
        // 0 and +inf are no limit; NaN and negative values are refused.
        let max_speed = match c.max_speed_mps {
            x if x.is_nan() || x < 0.0 => return Err(FmError::InvalidConfig),
            0.0 => f32::INFINITY,
            x => x,
        };
        if max_speed != f32::INFINITY && kind != RobotKind::DoubleIntegrator {
            return Err(FmError::InvalidConfig);
        }
        Ok(Self { planner, size, kind, samples, seed: c.seed, horizon, hold, safety, max_speed })
    }

    /// The robot model the planner plans for and the stages check against.
    fn robot(&self) -> Robot {
        self.kind.model().with_max_speed(self.max_speed)
    }

    fn variant(&self) -> Variant {
        match (self.planner, self.size) {
            (FmPlannerKind::Mppi, FmSize::Mcu) => Variant::MppiMcu,
            (FmPlannerKind::Mppi, FmSize::Paper) => Variant::MppiPaper,
            (_, FmSize::Mcu) => Variant::CfmMcu,
            (_, FmSize::Paper) => Variant::CfmPaper,
        }
    }

    /// The firmware's `mppi_mcu` / `mppi_paper` configuration.
    fn mppi(&self) -> MppiPlannerConfig {
        let mut cfg = match self.size {
            FmSize::Mcu => MppiPlannerConfig::mcu(self.kind),
            FmSize::Paper => MppiPlannerConfig::tuned(self.kind),
        };
        cfg.mppi.samples = self.samples.unwrap_or(cfg.mppi.samples);
        cfg.horizon = self.horizon;
        cfg
    }

    /// The firmware's `cfm_mcu` / `cfm_paper` configuration.
    fn cfm(&self) -> CfmPlannerConfig {
        let refinement = match self.planner {
            FmPlannerKind::Cfm => Refinement::None,
            FmPlannerKind::CfmMppi => Refinement::Joint,
            _ => Refinement::ModeSelective,
        };
        let mut cfg = match self.size {
            FmSize::Mcu => CfmPlannerConfig::mcu(self.kind, refinement),
            FmSize::Paper => CfmPlannerConfig::tuned(self.kind, refinement),
        };
        cfg.mppi.samples = self.samples.unwrap_or(cfg.mppi.samples);
        cfg.horizon = self.horizon;
        cfg
    }
}

// ---- layout of the observation's humans: read in place as the core's `Human` ------------

// `Human` is `{ pos: Vec2, vel: Vec2 }` and `Vec2` is nalgebra's `repr(C)` `[f32; 2]`. These
// checks make reading an `FmHuman` array as a `[Human]` sound: same size, alignment and field
// offsets, every field two `f32`s, no padding, and every bit pattern is a valid `f32`.
const _: () = {
    assert!(size_of::<Vec2>() == size_of::<FmVec2>() && align_of::<Vec2>() == align_of::<FmVec2>());
    assert!(size_of::<Human>() == size_of::<FmHuman>() && align_of::<Human>() == align_of::<FmHuman>());
    assert!(offset_of!(Human, pos) == offset_of!(FmHuman, pos));
    assert!(offset_of!(Human, vel) == offset_of!(FmHuman, vel));
    assert!(size_of::<FmHuman>() == 4 * size_of::<f32>());
};

fn v2(v: FmVec2) -> Vec2 {
    Vec2::new(v.x, v.y)
}

fn fm2(v: Vec2) -> FmVec2 {
    FmVec2 { x: v.x, y: v.y }
}

fn is_aligned<T>(p: *const T) -> bool {
    (p as usize).is_multiple_of(align_of::<T>())
}

/// Reads `*p` after the NULL and alignment checks.
///
/// # Safety
/// When not NULL and aligned, `p` points at a valid `T`.
unsafe fn read_checked<T: Copy>(p: *const T) -> Result<T, FmError> {
    if p.is_null() {
        return Err(FmError::NullPointer);
    }
    if !is_aligned(p) {
        return Err(FmError::Misaligned);
    }
    // SAFETY: not NULL, aligned, and valid by the caller's contract.
    Ok(unsafe { p.read() })
}

/// Runs `f`, turning a panic into [`FmError::Internal`] on hosted builds (a panic must not
/// unwind into C). Bare-metal builds abort through the panic handler instead.
fn guard(f: impl FnOnce() -> FmError) -> FmError {
    #[cfg(not(target_os = "none"))]
    {
        std::panic::catch_unwind(core::panic::AssertUnwindSafe(f)).unwrap_or(FmError::Internal)
    }
    #[cfg(target_os = "none")]
    {
        f()
    }
}

fn result(r: Result<(), FmError>) -> FmError {
    match r {
        Ok(()) => FmError::Ok,
        Err(e) => e,
    }
}

/// The planner behind a handle, and its stages.
///
/// # Safety
/// When not NULL, aligned and marked initialised, `p` points at storage written by
/// [`init_in`] and not de-initialised since, and nothing else accesses it during `'a`.
unsafe fn parts_mut<'a>(p: *mut FmPlanner) -> Result<Parts<'a>, FmError> {
    // SAFETY: forwarded contract.
    let header = unsafe { header_of(p) }?;
    let variant = Variant::from_u32(header.variant).ok_or(FmError::InvalidHandle)?;
    // SAFETY (each arm): the header says this storage holds a `Slot` of that type, fully
    // initialised by `init_in` (the magic is written last), exclusively ours for `'a`.
    Ok(unsafe {
        match variant {
            Variant::MppiMcu => (&mut *p.cast::<Slot<MppiMcu>>()).into(),
            Variant::MppiPaper => (&mut *p.cast::<Slot<MppiPaper>>()).into(),
            Variant::CfmMcu => (&mut *p.cast::<Slot<CfmMcu>>()).into(),
            Variant::CfmPaper => (&mut *p.cast::<Slot<CfmPaper>>()).into(),
        }
    })
}

/// The header of an initialised planner.
///
/// # Safety
/// As [`parts_mut`].
unsafe fn header_of(p: *mut FmPlanner) -> Result<Header, FmError> {
    // SAFETY: storage of a planner starts with a `Header` (caller's contract); NULL and
    // alignment are checked by `read_checked`.
    let header = unsafe { read_checked(p.cast::<Header>().cast_const()) }?;
    if header.magic != MAGIC {
        return Err(FmError::InvalidHandle);
    }
    Ok(header)
}

/// The model blob: the caller's, or the shipped int8 `mlp-h128` for NULL and length 0.
///
/// # Safety
/// When not NULL, `model` points at `len` readable bytes that stay valid and unchanged for as
/// long as the planner that borrows them lives (the C API's documented contract).
unsafe fn model_blob(model: *const u8, len: usize) -> Result<&'static [u8], FmError> {
    match (model.is_null(), len) {
        (true, 0) => Ok(flowmppi_models::MLP_H128_INT8),
        (true, _) => Err(FmError::NullPointer),
        (false, n) if n > isize::MAX as usize => Err(FmError::InvalidArgument),
        // SAFETY: caller's contract above; `u8` needs no alignment.
        (false, n) => Ok(unsafe { core::slice::from_raw_parts(model, n) }),
    }
}

/// Writes a planner of `cfg` into `storage` and returns its handle.
///
/// # Safety
/// `storage` points at `storage_size` writable bytes that nothing else uses while the planner
/// lives; the model as in [`model_blob`].
unsafe fn init_in(
    storage: *mut c_void,
    storage_size: usize,
    cfg: &Parsed,
    model: *const u8,
    model_len: usize,
    origin: u32,
) -> Result<*mut FmPlanner, FmError> {
    let variant = cfg.variant();
    if storage.is_null() {
        return Err(FmError::NullPointer);
    }
    if !(storage as usize).is_multiple_of(variant.align()) {
        return Err(FmError::Misaligned);
    }
    if storage_size < variant.size() {
        return Err(FmError::StorageTooSmall);
    }
    let header = storage.cast::<Header>();
    // SAFETY: `storage` is aligned for the slot (so for its header) and at least the slot's
    // size. Marking it not-a-planner first means a failed init leaves no valid handle.
    unsafe { header.write(Header::NONE) };
    let robot = cfg.robot();
    let hold = GoalHoldStage::new(robot, cfg.hold)?;
    let safety = SafetyFilterStage::new(SafetyFilter::for_robot(robot, cfg.safety)?);
    match variant {
        Variant::MppiMcu | Variant::MppiPaper => {
            let mcfg = cfg.mppi();
            mcfg.validate().map_err(|_| FmError::InvalidConfig)?;
            if variant == Variant::MppiMcu {
                let slot = storage.cast::<Slot<MppiMcu>>();
                // SAFETY: aligned and large enough for `Slot<MppiMcu>` (checked above).
                unsafe { (&raw mut (*slot).planner).write(MppiPlanner::new(robot, mcfg, cfg.seed)) };
                // SAFETY: as above.
                unsafe { write_stages(slot, hold, safety) };
            } else {
                let slot = storage.cast::<Slot<MppiPaper>>();
                // SAFETY: as above, for `Slot<MppiPaper>`.
                unsafe { (&raw mut (*slot).planner).write(MppiPlanner::new(robot, mcfg, cfg.seed)) };
                // SAFETY: as above.
                unsafe { write_stages(slot, hold, safety) };
            }
        }
        Variant::CfmMcu | Variant::CfmPaper => {
            // SAFETY: forwarded contract of this function.
            let blob = unsafe { model_blob(model, model_len) }?;
            let field = Field::from_blob(blob).map_err(|_| FmError::InvalidModel)?;
            if variant == Variant::CfmMcu {
                let slot = storage.cast::<Slot<CfmMcu>>();
                // SAFETY: aligned and large enough for `Slot<CfmMcu>`; `MaybeUninit` may hold
                // anything, and `new_in` writes the whole planner in place before `Ok`.
                let place = unsafe { &mut *(&raw mut (*slot).planner).cast::<MaybeUninit<CfmMcu>>() };
                CfmMcu::new_in(place, field, robot, cfg.cfm(), cfg.seed)?;
                // SAFETY: as above.
                unsafe { write_stages(slot, hold, safety) };
            } else {
                let slot = storage.cast::<Slot<CfmPaper>>();
                // SAFETY: as above, for `Slot<CfmPaper>`.
                let place = unsafe { &mut *(&raw mut (*slot).planner).cast::<MaybeUninit<CfmPaper>>() };
                CfmPaper::new_in(place, field, robot, cfg.cfm(), cfg.seed)?;
                // SAFETY: as above.
                unsafe { write_stages(slot, hold, safety) };
            }
        }
    }
    // SAFETY: as for the first header write; the planner behind it is now initialised.
    unsafe { header.write(Header { magic: MAGIC, variant: variant as u32, origin }) };
    Ok(storage.cast::<FmPlanner>())
}

/// Writes the stages that run after the planner into its slot.
///
/// # Safety
/// `slot` is aligned and valid for writes of a `Slot<P>`.
unsafe fn write_stages<P>(slot: *mut Slot<P>, hold: GoalHoldStage<FM_HORIZON>, safety: SafetyFilterStage<FM_HORIZON>) {
    // SAFETY: caller's contract; raw field pointers, no reference to uninitialised memory.
    unsafe {
        (&raw mut (*slot).hold).write(hold);
        (&raw mut (*slot).safety).write(safety);
    }
}

// ---- the C functions ---------------------------------------------------------------------

/// Bytes of storage a planner of `config` needs; 0 when `config` is NULL, misaligned or holds
/// an unknown value. The size depends on the target (a 32-bit MCU needs less than a desktop).
///
/// # Safety
/// `config` is NULL or points at a valid `FmConfig`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fm_planner_size(config: *const FmConfig) -> usize {
    // SAFETY: caller's contract.
    match unsafe { read_checked(config) }.and_then(|c| Parsed::new(&c)) {
        Ok(p) => p.variant().size(),
        Err(_) => 0,
    }
}

/// The alignment, in bytes, the storage of a planner of `config` needs (at most
/// [`FM_STORAGE_ALIGN`]); 0 for a bad `config`, as [`fm_planner_size`].
///
/// # Safety
/// As [`fm_planner_size`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fm_planner_align(config: *const FmConfig) -> usize {
    // SAFETY: caller's contract.
    match unsafe { read_checked(config) }.and_then(|c| Parsed::new(&c)) {
        Ok(p) => p.variant().align(),
        Err(_) => 0,
    }
}

/// Builds a planner of `config` in place in `storage` (`storage_size` bytes, aligned to
/// [`fm_planner_align`]) and writes its handle to `*out`. The CFM planners use the model blob
/// `model` (`model_len` bytes, borrowed: keep it valid and unchanged while the planner
/// lives), or the shipped int8 `mlp-h128` when `model` is NULL and `model_len` is 0; "mppi"
/// ignores both.
///
/// Errors: [`FmError::NullPointer`], [`FmError::Misaligned`], [`FmError::StorageTooSmall`],
/// [`FmError::InvalidArgument`] (unknown enum value), [`FmError::InvalidConfig`] (e.g. a
/// sample count the core rejects), [`FmError::InvalidModel`], [`FmError::BufferTooSmall`] (a
/// model too large for the size's scratch). On error `*out` is left alone and `storage` holds
/// no planner.
///
/// # Safety
/// `storage` points at `storage_size` writable bytes used by nothing else until
/// [`fm_planner_deinit`]; `config` and `out` are NULL or valid; `model` as above.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fm_planner_init(
    storage: *mut c_void,
    storage_size: usize,
    config: *const FmConfig,
    model: *const u8,
    model_len: usize,
    out: *mut *mut FmPlanner,
) -> FmError {
    guard(|| {
        result((|| {
            // SAFETY: caller's contract for `config`.
            let cfg = Parsed::new(&unsafe { read_checked(config) }?)?;
            if out.is_null() {
                return Err(FmError::NullPointer);
            }
            if !is_aligned(out) {
                return Err(FmError::Misaligned);
            }
            // SAFETY: caller's contract for `storage` and `model`.
            let handle = unsafe { init_in(storage, storage_size, &cfg, model, model_len, ORIGIN_CALLER) }?;
            // SAFETY: `out` is not NULL, aligned, and valid by the caller's contract.
            unsafe { out.write(handle) };
            Ok(())
        })())
    })
}

/// Ends a planner built by [`fm_planner_init`]: its storage no longer holds a planner (later
/// calls with the handle return [`FmError::InvalidHandle`]) and may be reused or released.
/// A planner of `fm_planner_new` is refused with [`FmError::InvalidHandle`] (free it with
/// `fm_planner_free`).
///
/// # Safety
/// `planner` is NULL or a pointer into storage that is still valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fm_planner_deinit(planner: *mut FmPlanner) -> FmError {
    guard(|| {
        result((|| {
            // SAFETY: caller's contract; checks the handle.
            if unsafe { header_of(planner) }?.origin != ORIGIN_CALLER {
                return Err(FmError::InvalidHandle);
            }
            // SAFETY: a valid handle starts with an aligned, writable `Header`. The planners
            // own no resources (no `Drop`), so forgetting them is all that is needed.
            unsafe { planner.cast::<Header>().write(Header::NONE) };
            Ok(())
        })())
    })
}

/// Plans one step from `obs` and writes the result to `*plan`; the first
/// `min(plan->sequence_len, sequence_capacity)` controls of the planned sequence go to
/// `sequence` (which may be NULL when `sequence_capacity` is 0; [`FM_HORIZON`] entries always
/// suffice). Call it once per control period ([`FM_DT`]); the planner assumes the control it
/// returned was executed.
///
/// Errors: [`FmError::NullPointer`], [`FmError::Misaligned`], [`FmError::InvalidHandle`],
/// [`FmError::InvalidArgument`] (a human count too large for memory), and the core's:
/// [`FmError::InvalidRobotState`], [`FmError::InvalidGoal`], … On an error `*plan` and
/// `sequence` are left alone, the robot should brake, and the planner stays usable.
///
/// # Safety
/// `planner` is NULL or a handle of [`fm_planner_init`]/`fm_planner_new`; `obs` and `plan` are
/// NULL or valid; `obs->humans` points at `obs->human_count` humans; `sequence` points at
/// `sequence_capacity` writable `FmVec2`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fm_planner_plan(
    planner: *mut FmPlanner,
    obs: *const FmObservation,
    plan: *mut FmPlan,
    sequence: *mut FmVec2,
    sequence_capacity: usize,
) -> FmError {
    guard(|| {
        result((|| {
            // SAFETY: caller's contract.
            let p = unsafe { parts_mut(planner) }?;
            // SAFETY: caller's contract.
            let o = unsafe { read_checked(obs) }?;
            if plan.is_null() || (sequence.is_null() && sequence_capacity > 0) {
                return Err(FmError::NullPointer);
            }
            if !is_aligned(plan) || !is_aligned(sequence) {
                return Err(FmError::Misaligned);
            }
            let humans: &[Human] = match o.human_count {
                0 => &[],
                _ if o.humans.is_null() => return Err(FmError::NullPointer),
                _ if !is_aligned(o.humans) => return Err(FmError::Misaligned),
                n if n > isize::MAX as usize / size_of::<FmHuman>() => return Err(FmError::InvalidArgument),
                // SAFETY: `n` humans at `o.humans` (caller's contract), aligned, and `FmHuman`
                // has `Human`'s layout (the compile-time checks above).
                n => unsafe { core::slice::from_raw_parts(o.humans.cast::<Human>(), n) },
            };
            let r = o.robot;
            let observation = Observation {
                robot: RobotState { pos: v2(r.pos), heading: r.heading, vel: v2(r.vel) },
                goal: v2(o.goal),
                humans,
            };
            let planned = p.planner.plan(&observation);
            let planned = p.hold.apply(&observation, planned);
            let out = p.safety.apply(&observation, planned)?;
            let n = out.sequence.len().min(sequence_capacity);
            for (k, u) in out.sequence[..n].iter().enumerate() {
                // SAFETY: `k < sequence_capacity` writable, aligned entries (caller's contract).
                unsafe { sequence.add(k).write(fm2(*u)) };
            }
            let (control, cost, sequence_len) = (fm2(out.control), out.cost, out.sequence.len());
            let flags = if p.hold.last_step_held_goal() { FM_PLAN_HELD_GOAL } else { 0 }
                | if p.safety.last_step_intervened() { FM_PLAN_SAFETY_INTERVENED } else { 0 };
            let result = FmPlan { control, cost, sequence_len, flags };
            // SAFETY: not NULL, aligned, valid by the caller's contract.
            unsafe { plan.write(result) };
            Ok(())
        })())
    })
}

/// Starts a new episode: the planner forgets its previous solution, history and step count
/// and reseeds with `seed`.
///
/// # Safety
/// As for [`fm_planner_plan`]'s `planner`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fm_planner_reset(planner: *mut FmPlanner, seed: u64) -> FmError {
    guard(|| {
        result((|| {
            // SAFETY: caller's contract.
            let p = unsafe { parts_mut(planner) }?;
            p.planner.reset(seed);
            p.hold.reset();
            p.safety.reset();
            Ok(())
        })())
    })
}

/// The planner's name ("mppi", "cfm", "cfm-mppi", "cfm-mppi-star"), a static NUL-terminated
/// string; NULL for an invalid handle.
///
/// # Safety
/// As for [`fm_planner_plan`]'s `planner`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fm_planner_name(planner: *mut FmPlanner) -> *const c_char {
    // SAFETY: caller's contract.
    let name = match unsafe { parts_mut(planner) } {
        Ok(p) => p.planner.name(),
        Err(_) => return core::ptr::null(),
    };
    let c = match name {
        "mppi" => c"mppi",
        "cfm" => c"cfm",
        "cfm-mppi" => c"cfm-mppi",
        "cfm-mppi-star" => c"cfm-mppi-star",
        _ => c"unknown",
    };
    c.as_ptr()
}

/// A static NUL-terminated message for an error value (`FmError` or any other integer).
#[unsafe(no_mangle)]
pub extern "C" fn fm_error_message(error: i32) -> *const c_char {
    let e = match error {
        0 => FmError::Ok,
        1 => FmError::NullPointer,
        2 => FmError::Misaligned,
        3 => FmError::StorageTooSmall,
        4 => FmError::InvalidHandle,
        5 => FmError::InvalidArgument,
        6 => FmError::InvalidRobotState,
        7 => FmError::InvalidGoal,
        8 => FmError::BufferTooSmall,
        9 => FmError::EmptySequence,
        10 => FmError::InvalidConfig,
        11 => FmError::NonFiniteInput,
        12 => FmError::InvalidModel,
        13 => FmError::Internal,
        14 => FmError::OutOfMemory,
        _ => return c"unknown error".as_ptr(),
    };
    e.message().as_ptr()
}

/// Builds a planner as [`fm_planner_init`] does, in storage allocated once on the heap, and
/// writes its handle to `*out`; release it with [`fm_planner_free`]. Hosted builds only.
///
/// # Safety
/// `config` and `out` are NULL or valid; `model` as for [`fm_planner_init`].
#[cfg(not(target_os = "none"))]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fm_planner_new(
    config: *const FmConfig,
    model: *const u8,
    model_len: usize,
    out: *mut *mut FmPlanner,
) -> FmError {
    guard(|| {
        result((|| {
            // SAFETY: caller's contract for `config`.
            let cfg = Parsed::new(&unsafe { read_checked(config) }?)?;
            if out.is_null() {
                return Err(FmError::NullPointer);
            }
            if !is_aligned(out) {
                return Err(FmError::Misaligned);
            }
            let v = cfg.variant();
            let layout = heap_layout(v).ok_or(FmError::InvalidArgument)?;
            // SAFETY: the layout has a non-zero size (a slot holds at least its header).
            let storage = unsafe { std::alloc::alloc(layout) };
            if storage.is_null() {
                return Err(FmError::OutOfMemory);
            }
            // SAFETY: freshly allocated, `v.size()` bytes aligned to `v.align()`, ours alone.
            match unsafe { init_in(storage.cast(), v.size(), &cfg, model, model_len, ORIGIN_HEAP) } {
                // SAFETY: `out` is not NULL, aligned, and valid by the caller's contract.
                Ok(handle) => unsafe { out.write(handle) },
                Err(e) => {
                    // SAFETY: allocated above with this layout, not handed out.
                    unsafe { std::alloc::dealloc(storage, layout) };
                    return Err(e);
                }
            }
            Ok(())
        })())
    })
}

#[cfg(not(target_os = "none"))]
fn heap_layout(v: Variant) -> Option<core::alloc::Layout> {
    core::alloc::Layout::from_size_align(v.size(), v.align()).ok()
}

/// Releases a planner of [`fm_planner_new`]. NULL does nothing; a pointer that is not a planner
/// of `fm_planner_new` (one of [`fm_planner_init`], or one already freed, as far as its memory
/// still shows it) returns [`FmError::InvalidHandle`] and is not released. Hosted builds only.
///
/// # Safety
/// `planner` is NULL or a handle of [`fm_planner_new`] not freed yet.
#[cfg(not(target_os = "none"))]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fm_planner_free(planner: *mut FmPlanner) -> FmError {
    if planner.is_null() {
        return FmError::Ok;
    }
    guard(|| {
        result((|| {
            // SAFETY: caller's contract; checks the handle.
            let header = unsafe { header_of(planner) }?;
            if header.origin != ORIGIN_HEAP {
                return Err(FmError::InvalidHandle);
            }
            let v = Variant::from_u32(header.variant).ok_or(FmError::InvalidHandle)?;
            let layout = heap_layout(v).ok_or(FmError::InvalidHandle)?;
            // SAFETY: the handle came from `fm_planner_new`, which allocated exactly this
            // layout for this variant; clearing the magic first catches a double free that
            // reaches memory not yet reused.
            unsafe {
                planner.cast::<Header>().write(Header::NONE);
                std::alloc::dealloc(planner.cast(), layout);
            }
            Ok(())
        })())
    })
}

/// The library's version, a static NUL-terminated string ("0.1.0").
#[unsafe(no_mangle)]
pub extern "C" fn fm_version() -> *const c_char {
    const V: &core::ffi::CStr =
        match core::ffi::CStr::from_bytes_with_nul(concat!(env!("CARGO_PKG_VERSION"), "\0").as_bytes()) {
            Ok(c) => c,
            Err(_) => c"?",
        };
    V.as_ptr()
}

/// The last resort of bare-metal builds: the core does not panic on any input, so this is
/// never reached in practice; it parks the CPU (a watchdog can then reset it).
#[cfg(all(target_os = "none", feature = "panic-handler", not(test)))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    loop {
        core::hint::spin_loop();
    }
}
