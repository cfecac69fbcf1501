//! The float type behind the rewards: `f32` on the robot, `f64` in gradient tests.

use nalgebra::RealField;

/// A real scalar: `f32` or `f64`. The rewards are generic over it so that their analytic
/// gradients can be checked against finite differences in `f64`; the planner uses `f32`.
pub trait Real: RealField + Copy {
    /// Converts an `f32` (exact for both implementors).
    fn of(x: f32) -> Self;
    /// Converts to `f32` (rounds for `f64`).
    fn to_f32(self) -> f32;
    /// `true` when neither NaN nor infinite.
    fn finite(self) -> bool;
}

impl Real for f32 {
    #[inline]
    fn of(x: f32) -> Self {
        x
    }
    #[inline]
    fn to_f32(self) -> f32 {
        self
    }
    #[inline]
    fn finite(self) -> bool {
        self.is_finite()
    }
}

impl Real for f64 {
    #[inline]
    fn of(x: f32) -> Self {
        x as f64
    }
    #[inline]
    fn to_f32(self) -> f32 {
        self as f32
    }
    #[inline]
    fn finite(self) -> bool {
        self.is_finite()
    }
}
