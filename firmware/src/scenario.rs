//! The recorded-scenario file that the firmware replays, format "FMSC" version 1.
//!
//! Written on the host by `flowmppi firmware-scenario` (`host/src/firmware_scenario.rs`),
//! embedded in the firmware with `include_bytes!`, and read by both with this decoder (the
//! host test includes this file by path), so both sides see the same observations.
//!
//! Layout, all little-endian, no padding, `f32` as IEEE-754 bits:
//!
//! | offset | size | field                                   |
//! |--------|------|-----------------------------------------|
//! | 0      | 4    | magic `b"FMSC"`                         |
//! | 4      | 4    | version, `u32` = 1                      |
//! | 8      | 4    | number of steps `T`, `u32`              |
//! | 12     | 4    | scenario seed the host recorded, `u32`  |
//!
//! then `T` steps, each:
//!
//! | size     | field                                                        |
//! |----------|--------------------------------------------------------------|
//! | 5 × 4    | robot state: pos.x, pos.y, heading, vel.x, vel.y (`f32`)     |
//! | 2 × 4    | goal: x, y (`f32`)                                           |
//! | 4        | number of humans `n`, `u32`                                  |
//! | n × 16   | each human: pos.x, pos.y, vel.x, vel.y (`f32`)               |
//!
//! The file ends exactly after the last step. Everything is in the world frame, metres and
//! m/s, as [`Observation`] expects.

use flowmppi_core::{Human, Observation, RobotState, Vec2};

/// The file's first four bytes.
pub const MAGIC: [u8; 4] = *b"FMSC";
/// The format version this decoder reads.
pub const VERSION: u32 = 1;
/// Header length in bytes.
pub const HEADER_LEN: usize = 16;
/// Bytes of one step before its humans.
pub const STEP_FIXED_LEN: usize = 5 * 4 + 2 * 4 + 4;
/// Bytes of one human.
pub const HUMAN_LEN: usize = 16;

/// Why a scenario file was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScenarioError {
    /// Not `FMSC`.
    BadMagic,
    /// A version other than [`VERSION`].
    BadVersion(u32),
    /// The file ends inside the header or a step.
    Truncated,
    /// Bytes after the last step.
    TrailingBytes,
    /// A step has more humans than the caller's buffer holds.
    TooManyHumans(usize),
}

/// A validated scenario file, borrowed.
#[derive(Debug, Clone, Copy)]
pub struct Scenario<'a> {
    steps: usize,
    seed: u32,
    body: &'a [u8],
}

fn u32_at(b: &[u8], at: usize) -> Result<u32, ScenarioError> {
    let w = b.get(at..at + 4).ok_or(ScenarioError::Truncated)?;
    Ok(u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
}

fn f32_at(b: &[u8], at: usize) -> Result<f32, ScenarioError> {
    u32_at(b, at).map(f32::from_bits)
}

impl<'a> Scenario<'a> {
    /// Checks the header and that the steps exactly fill the file.
    ///
    /// # Errors
    /// See [`ScenarioError`].
    pub fn parse(bytes: &'a [u8]) -> Result<Self, ScenarioError> {
        if bytes.len() < HEADER_LEN {
            return Err(ScenarioError::Truncated);
        }
        if bytes[..4] != MAGIC {
            return Err(ScenarioError::BadMagic);
        }
        let version = u32_at(bytes, 4)?;
        if version != VERSION {
            return Err(ScenarioError::BadVersion(version));
        }
        let steps = u32_at(bytes, 8)? as usize;
        let seed = u32_at(bytes, 12)?;
        let body = &bytes[HEADER_LEN..];
        let mut at = 0usize;
        for _ in 0..steps {
            let n = u32_at(body, at + STEP_FIXED_LEN - 4)? as usize;
            at = n
                .checked_mul(HUMAN_LEN)
                .and_then(|h| h.checked_add(at + STEP_FIXED_LEN))
                .ok_or(ScenarioError::Truncated)?;
            if at > body.len() {
                return Err(ScenarioError::Truncated);
            }
        }
        if at != body.len() {
            return Err(ScenarioError::TrailingBytes);
        }
        Ok(Self { steps, seed, body })
    }

    /// Number of recorded steps.
    pub fn len(&self) -> usize {
        self.steps
    }

    /// `true` when there is no step.
    pub fn is_empty(&self) -> bool {
        self.steps == 0
    }

    /// The seed of the crowd the host recorded (informative only).
    pub fn seed(&self) -> u32 {
        self.seed
    }

    /// The steps in order.
    pub fn steps(&self) -> Steps<'a> {
        Steps { rest: self.body, left: self.steps }
    }
}

/// Reads the steps of a [`Scenario`] one after the other, without allocating.
#[derive(Debug, Clone)]
pub struct Steps<'a> {
    rest: &'a [u8],
    left: usize,
}

impl Steps<'_> {
    /// The next step's observation, its humans decoded into `humans` (the first `n` entries);
    /// `Ok(None)` after the last step.
    ///
    /// # Errors
    /// [`ScenarioError::TooManyHumans`] when `humans` is shorter than the step's count.
    pub fn next_into<'b>(&mut self, humans: &'b mut [Human]) -> Result<Option<Observation<'b>>, ScenarioError> {
        if self.left == 0 {
            return Ok(None);
        }
        let b = self.rest;
        let f = |i: usize| f32_at(b, 4 * i);
        let robot = RobotState { pos: Vec2::new(f(0)?, f(1)?), heading: f(2)?, vel: Vec2::new(f(3)?, f(4)?) };
        let goal = Vec2::new(f(5)?, f(6)?);
        let n = u32_at(b, STEP_FIXED_LEN - 4)? as usize;
        if n > humans.len() {
            return Err(ScenarioError::TooManyHumans(n));
        }
        for (i, h) in humans[..n].iter_mut().enumerate() {
            let at = STEP_FIXED_LEN + i * HUMAN_LEN;
            let g = |j: usize| f32_at(b, at + 4 * j);
            *h = Human::new(Vec2::new(g(0)?, g(1)?), Vec2::new(g(2)?, g(3)?));
        }
        self.rest = &b[STEP_FIXED_LEN + n * HUMAN_LEN..];
        self.left -= 1;
        Ok(Some(Observation { robot, goal, humans: &humans[..n] }))
    }
}
