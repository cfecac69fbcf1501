//! # flowmppi-core
//!
//! The allocation-free, `no_std` core of the CFM-MPPI social-navigation planner
//! ("Unified Generation-Refinement Planning: Bridging Guided Flow Matching and
//! Sampling-Based MPC for Social Navigation").
//!
//! The same code runs on a Cortex-M7 (`thumbv7em-none-eabihf`) and on the desktop.
//! It never allocates and never panics on bad input: every buffer lives in a struct
//! that the caller owns, sizes are constants or const generics, and bad input gets an
//! [`Error`] or a documented safe fallback.
//!
//! ## The flow of one planning step
//! Each stage is one module (the crate's modules are listed in this order):
//! ```text
//! Observation (robot state, goal, humans)      caller (crowd sim, replay, sensors)
//!    │
//!    ▼
//! 1 Scene: nearest N humans, constant-velocity  scene
//!    │  prediction over the horizon
//!    ▼
//! 2 Prior: the CFM velocity field v_θ(z, g, τ)  prior (MLP or transformer, f32 or int8)
//!    │
//!    ▼
//! 3 Guidance: S sequences sampled along v_θ,    guidance::sampler, guidance::reward
//!    │  bent by the CBF safety and goal rewards'
//!    │  exact gradients
//!    ▼
//!   Robot model: velocity sequence → controls   robot
//!    │
//!    ▼
//! 4 Refinement costs of every candidate         refine::cost
//!    │
//!    ▼
//! 5 Mode selection (K* lowest, or diverse)      select
//!    │
//!    ▼
//! 4 One-pass MPPI refinement of each mode       refine::mppi
//!    │
//!    ▼
//! 6 Plan: control to execute + planned sequence planner (ties the stages together)
//!    │
//!    ▼
//!   Goal hold (optional): brake and stand once  goal_hold
//!      arrived, while standing is clear
//!    │
//!    ▼
//!   Safety filter (optional): brake or escape   safety
//!      when braking after the control is unsafe
//! ```
//! Shared by every stage: [`budget`] (anytime limits), [`error`], [`math`] (lane-wise
//! functions, `LowestK`, the real type) and [`rng`].
//!
//! ## Units and frames
//! - Lengths in metres, times in seconds, velocities in m/s, angles in radians.
//! - [`Observation`], [`Scene`] and [`RobotState`] are in the **world frame**.
//! - The guidance rewards work in the model's **scaled, robot-relative frame**: positions
//!   relative to the robot's current position, divided by [`guidance::reward::GuidanceParams::scale`]
//!   (10 in the reference).
//! - One control step lasts [`DT`] = 0.1 s. Control `u_t` of a sequence moves the robot from
//!   time `t·dt` to `(t+1)·dt`; it is always compared with the humans predicted at
//!   `(t+1)·dt`, the same instant.

#![no_std]
// Two modules may use `unsafe`, each for register-only `asm!` on ARM: the three ARMv7E-M DSP
// instructions of `prior::intdot` and the FPU square root of `math::lanes::sqrt`; everything else
// is safe code.
#![deny(unsafe_code)]
#![warn(missing_docs)]

#[cfg(feature = "std")]
extern crate std;

// The stages of a planning step, in the order a plan flows through them (the diagram above).
pub mod goal_hold;
pub mod guidance;
pub mod planner;
pub mod prior;
pub mod refine;
pub mod robot;
pub mod safety;
pub mod scene;
pub mod select;

// What every stage shares.
pub mod budget;
pub mod error;
pub mod math;
pub mod rng;

pub use error::{BlobError, ConfigError, Error};
pub use planner::{Plan, Planner};
pub use robot::{
    ControlLimits, DoubleIntegrator, LaneStates, Robot, RobotKind, RobotModel, RobotState, SingleIntegrator, Unicycle,
};
pub use scene::{Human, Observation, Scene, SceneReport};

/// A 2-D vector in metres (positions) or m/s (velocities), world frame unless stated.
pub type Vec2 = nalgebra::Vector2<f32>;

/// Control period in seconds (10 Hz), used by every model and cost.
pub const DT: f32 = 0.1;

/// Plan and episode horizon of the reference protocol, in steps (8 s).
pub const HORIZON: usize = 80;

/// The protocol's collision radius, metres: a robot–human centre distance below it is a
/// collision. The reference's CBF guidance radius and MPPI proximity radius default to it.
pub const COLLISION_RADIUS_M: f32 = 0.5;
