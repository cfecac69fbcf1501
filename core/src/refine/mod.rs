//! Stage 4 of a planning step: **refinement**. The guided candidates, tracked into robot
//! controls, are scored by the MPPI costs and the chosen modes refined by MPPI.
//!
//! - [`cost`]: stage, terminal and selection costs in the world frame (metres), batched
//!   over [`crate::math::lanes::LANES`] rollouts;
//! - [`mppi`]: one-pass MPPI ([`mppi::Mppi`]) and mode-selective MPPI over candidates
//!   ([`mppi::ModeSelectiveMppi`]); which candidates become modes is [`crate::select`].

pub mod cost;
pub mod mppi;
