//! Numeric helpers every stage shares, each bit for bit the same on every target.
//!
//! - [`lanes`]: lane-wise `exp`, `sin`/`cos`, square root and norm for batched rollouts;
//! - [`lowest`]: [`lowest::LowestK`], the `K` smallest keys of a stream in a fixed array;
//! - [`real`]: the float type behind the rewards (`f32` on the robot, `f64` in gradient tests);
//! - [`wide`]: [`wide::F32x8`], eight lanes as one AVX register where the target has one.

pub mod lanes;
pub mod lowest;
pub mod real;
pub mod wide;
