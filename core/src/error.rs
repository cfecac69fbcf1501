//! The core's error type: small, `Copy`, and without payload allocation.

use core::fmt;

/// What can go wrong in the core. Every fallible function returns one of these instead of
/// panicking.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error {
    /// The robot state holds a NaN or an infinity.
    InvalidRobotState,
    /// The goal holds a NaN or an infinity.
    InvalidGoal,
    /// A caller-owned buffer is shorter than the operation needs.
    BufferTooSmall,
    /// A sequence of length zero was given where at least one step is needed.
    EmptySequence,
    /// A configuration value is out of its documented range (e.g. a negative temperature).
    InvalidConfig,
    /// An input holds a NaN or an infinity where only finite values make sense.
    NonFiniteInput,
    /// A model blob is truncated, corrupt, of another version, or does not fit the buffers.
    InvalidModel,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Error::InvalidRobotState => "robot state is not finite",
            Error::InvalidGoal => "goal is not finite",
            Error::BufferTooSmall => "buffer too small",
            Error::EmptySequence => "empty sequence",
            Error::InvalidConfig => "invalid configuration",
            Error::NonFiniteInput => "input is not finite",
            Error::InvalidModel => "invalid model blob",
        };
        f.write_str(s)
    }
}

impl core::error::Error for Error {}
