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
    /// A configuration value is out of its documented range (e.g. a negative temperature);
    /// the [`ConfigError`] names the field and its invariant.
    InvalidConfig(ConfigError),
    /// An input holds a NaN or an infinity where only finite values make sense.
    NonFiniteInput,
    /// A model blob is truncated, corrupt, of another version, or does not fit the buffers;
    /// the [`BlobError`] says which check failed.
    InvalidModel(BlobError),
    /// A sequence is longer than the velocity field was built for (its `max_len`).
    SequenceTooLong,
    /// An invariant of the planner itself failed (an index its own buffers should always
    /// hold): a bug, never the caller's input. The caller brakes as for any error.
    Internal,
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            Error::InvalidRobotState => "robot state is not finite",
            Error::InvalidGoal => "goal is not finite",
            Error::BufferTooSmall => "buffer too small",
            Error::EmptySequence => "empty sequence",
            Error::InvalidConfig(e) => return write!(f, "invalid configuration: {e}"),
            Error::NonFiniteInput => "input is not finite",
            Error::InvalidModel(e) => return write!(f, "invalid model blob: {e}"),
            Error::SequenceTooLong => "sequence longer than the velocity field's max_len",
            Error::Internal => "internal planner invariant failed (a bug)",
        };
        f.write_str(s)
    }
}

impl core::error::Error for Error {}

/// Which field of a planner configuration is out of its documented range.
///
/// Returned by the `validate` methods of the configuration types ([`crate::guidance::sampler::SamplerConfig`],
/// [`crate::refine::mppi::MppiParams`], [`crate::refine::cost::CostParams`], the planner configurations). A
/// planner constructor that meets one reports it as [`Error::InvalidConfig`]. [`ConfigError::field`]
/// names the field by its path in a planner configuration file (`sampler.cold_schedule`), so
/// the host and the core report the same fault with the same words.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigError {
    /// The cold schedule must have ≥ 2 finite flow times, increasing strictly in [0, 1], ending at 1.
    ColdSchedule,
    /// The warm schedule must have ≥ 2 finite flow times, increasing strictly in [0, 1], ending at 1.
    WarmSchedule,
    /// There must be at least one block safety weight, each finite.
    SafetyWeights,
    /// The guidance goal weight must be finite.
    GoalWeight,
    /// The CBF markup base must be finite and positive.
    Markup,
    /// The inpainted history is longer than the planner keeps ([`crate::planner::MAX_HISTORY`]).
    History,
    /// The model scale must be finite and positive.
    GuidanceScale,
    /// The guidance safety radius must be finite and ≥ 0 (m).
    GuidanceRadius,
    /// The CBF gain α must be finite (1/s).
    GuidanceAlpha,
    /// The top-k weights must be finite.
    GuidanceTopWeights,
    /// The guidance step length must be finite and positive (s).
    GuidanceDt,
    /// An MPPI run needs at least one sample.
    MppiSamples,
    /// The MPPI temperature λ must be finite and positive.
    MppiLambda,
    /// The MPPI perturbation σ must be finite and ≥ 0 in both components.
    MppiSigma,
    /// An MPPI run needs at least one iteration.
    MppiIterations,
    /// Every cost weight must be finite and ≥ 0.
    CostWeight,
    /// The proximity steepness β must be finite and positive (1/m).
    CostBeta,
    /// The proximity radius must be finite and ≥ 0 (m).
    CostRadius,
    /// The proximity decay γ must be finite and in [0, 1].
    CostDecay,
    /// The proximity cap must be finite and at least 1.
    CostCap,
    /// The speed weight must be finite and ≥ 0 (1/(m/s)).
    CostSpeedWeight,
    /// The speed limit of the speed term must be finite and ≥ 0 (m/s).
    CostSpeedLimit,
    /// The speed term's zone must be ≥ 0 (m; infinite: every step).
    CostSpeedZone,
    /// The prediction margin's gain must be finite and ≥ 0.
    CostMarginGain,
    /// The prediction margin's largest value must be finite and ≥ 0 (m).
    CostMarginMax,
    /// The prediction margin's least speed must be finite and ≥ 0 (m/s).
    CostMarginMinSpeed,
    /// Mode-selective MPPI needs at least one mode (K* ≥ 1).
    Modes,
    /// A shrinking horizon needs an episode of at least one step.
    EpisodeSteps,
    /// The samples' arrival speed must be finite and ≥ 0 (m/s).
    ArrivalSpeed,
    /// The modes' minimum separation must be finite and ≥ 0 (m).
    Diversity,
    /// The modes' key point must be at least one step ahead.
    DiversitySteps,
    /// The warm start's restart clearance must be finite and ≥ 0 (m).
    RestartClearance,
    /// The goal plan's speed must be finite and ≥ 0 (m/s).
    GoalPlanSpeed,
    /// The warm start's restart check needs at least one step.
    RestartSteps,
    /// The safety filter's radius must be finite and ≥ 0 (m).
    SafetyRadius,
    /// The safety filter's look-ahead must be 1 to 50 steps.
    SafetyLookahead,
    /// The safety filter's escape hold must be 1 step up to the look-ahead.
    SafetyHold,
    /// The goal hold's radius must be finite and ≥ 0 (m).
    GoalHoldRadius,
    /// The goal hold's clearance must be finite and ≥ 0 (m).
    GoalHoldClearance,
    /// The goal hold's look-ahead must be 1 to 50 steps.
    GoalHoldLookahead,
    /// DDIM needs 1 to [`crate::guidance::sampler::MAX_DDIM_STEPS`] steps, at most all of
    /// them guided.
    DdimSteps,
    /// A DDIM sampler cannot warm-start (the diffusion planners run cold).
    DdimWarmStart,
}

impl ConfigError {
    /// The field's path in a planner configuration file, e.g. `"sampler.cold_schedule"`.
    ///
    /// The MPPI fields (`samples`, `lambda`, `sigma`, `iterations`) are relative to the
    /// section they are read from: `refine.` for the CFM planners' per-mode MPPI, `mppi.` for
    /// the plain MPPI planner.
    pub const fn field(self) -> &'static str {
        match self {
            ConfigError::ColdSchedule => "sampler.cold_schedule",
            ConfigError::WarmSchedule => "sampler.warm_schedule",
            ConfigError::SafetyWeights => "sampler.w_safe",
            ConfigError::GoalWeight => "sampler.goal_weight",
            ConfigError::Markup => "sampler.markup",
            ConfigError::History => "sampler.history",
            ConfigError::GuidanceScale => "guidance.scale",
            ConfigError::GuidanceRadius => "guidance.radius_m",
            ConfigError::GuidanceAlpha => "guidance.alpha",
            ConfigError::GuidanceTopWeights => "guidance.top_weights",
            ConfigError::GuidanceDt => "guidance.dt",
            ConfigError::MppiSamples => "samples",
            ConfigError::MppiLambda => "lambda",
            ConfigError::MppiSigma => "sigma",
            ConfigError::MppiIterations => "iterations",
            ConfigError::CostWeight => "cost",
            ConfigError::CostBeta => "cost.beta",
            ConfigError::CostRadius => "cost.radius_m",
            ConfigError::CostDecay => "cost.proximity_decay",
            ConfigError::CostCap => "cost.proximity_cap",
            ConfigError::CostSpeedWeight => "cost.speed_weight",
            ConfigError::CostSpeedLimit => "cost.speed_limit_mps",
            ConfigError::CostSpeedZone => "cost.speed_zone_m",
            ConfigError::CostMarginGain => "cost.prediction_margin_gain",
            ConfigError::CostMarginMax => "cost.prediction_margin_max_m",
            ConfigError::CostMarginMinSpeed => "cost.prediction_margin_min_speed_mps",
            ConfigError::Modes => "refine.modes",
            ConfigError::EpisodeSteps => "horizon.episode_steps",
            ConfigError::ArrivalSpeed => "sampler.arrival_speed",
            ConfigError::Diversity => "refine.diversity_m",
            ConfigError::DiversitySteps => "refine.diversity_steps",
            ConfigError::RestartClearance => "warm.restart_clearance_m",
            ConfigError::GoalPlanSpeed => "refine.goal_plan_speed",
            ConfigError::RestartSteps => "warm.restart_steps",
            ConfigError::SafetyRadius => "safety.radius_m",
            ConfigError::SafetyLookahead => "safety.lookahead_steps",
            ConfigError::SafetyHold => "safety.hold_steps",
            ConfigError::GoalHoldRadius => "goal_hold.radius_m",
            ConfigError::GoalHoldClearance => "goal_hold.clearance_m",
            ConfigError::GoalHoldLookahead => "goal_hold.lookahead_steps",
            ConfigError::DdimSteps => "sampler.ddim_steps",
            ConfigError::DdimWarmStart => "warm.source",
        }
    }

    /// The invariant the field breaks, in a few words.
    pub const fn invariant(self) -> &'static str {
        match self {
            ConfigError::ColdSchedule | ConfigError::WarmSchedule => {
                "needs at least 2 finite flow times, increasing strictly within [0, 1] and ending at 1"
            }
            ConfigError::SafetyWeights => "needs at least one weight, each finite",
            ConfigError::GoalWeight | ConfigError::GuidanceAlpha | ConfigError::GuidanceTopWeights => "must be finite",
            ConfigError::Markup
            | ConfigError::GuidanceScale
            | ConfigError::GuidanceDt
            | ConfigError::MppiLambda
            | ConfigError::CostBeta => "must be finite and positive",
            ConfigError::History => "is longer than the planner keeps (16)",
            ConfigError::GuidanceRadius
            | ConfigError::MppiSigma
            | ConfigError::CostRadius
            | ConfigError::ArrivalSpeed
            | ConfigError::Diversity
            | ConfigError::RestartClearance
            | ConfigError::GoalPlanSpeed
            | ConfigError::CostSpeedWeight
            | ConfigError::CostSpeedLimit
            | ConfigError::CostMarginGain
            | ConfigError::CostMarginMax
            | ConfigError::CostMarginMinSpeed => "must be finite and not negative",
            ConfigError::MppiSamples
            | ConfigError::MppiIterations
            | ConfigError::Modes
            | ConfigError::EpisodeSteps
            | ConfigError::DiversitySteps
            | ConfigError::RestartSteps => "must be at least 1",
            ConfigError::CostWeight => "every weight must be finite and not negative",
            ConfigError::CostDecay => "must lie in [0, 1]",
            ConfigError::CostCap => "must be finite and at least 1",
            ConfigError::CostSpeedZone => "must not be negative (inf: every step)",
            ConfigError::SafetyRadius | ConfigError::GoalHoldRadius | ConfigError::GoalHoldClearance => {
                "must be finite and not negative"
            }
            ConfigError::SafetyLookahead | ConfigError::GoalHoldLookahead => "must be 1 to 50 steps",
            ConfigError::SafetyHold => "must be 1 step up to the look-ahead",
            ConfigError::DdimSteps => "must be 1 to 1000, with sampler.ddim_guided_steps at most as many",
            ConfigError::DdimWarmStart => "must be \"none\" with the ddim generator",
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field(), self.invariant())
    }
}

impl core::error::Error for ConfigError {}

impl From<ConfigError> for Error {
    fn from(e: ConfigError) -> Self {
        Error::InvalidConfig(e)
    }
}

/// Why a model blob was rejected (the format is in [`crate::prior::blob`]).
///
/// Returned by [`crate::prior::Field::from_blob`] and the per-architecture parsers; it
/// converts into [`Error::InvalidModel`] with `?`. The checks run in the order of the
/// variants below, up to [`BlobError::Format`] on the header, then record by record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlobError {
    /// The first 4 bytes are not the magic `FMVF`: not a model blob.
    Magic,
    /// The format version is not the one this core reads.
    Version,
    /// The blob is shorter than its header, or its length field differs from its length
    /// (truncated, or bytes appended).
    Length,
    /// The FNV-1a checksum over the blob does not match the stored one (corrupt).
    Checksum,
    /// The weight format is neither f32 nor int8.
    Format,
    /// The architecture is unknown, or not the one asked for.
    Architecture,
    /// The hyper-parameters have the wrong count, or a value out of range (a dimension of 0
    /// or above `MAX_DIM`, too many frequencies, heads that do not divide the width).
    Hyperparameters,
    /// The model is larger than the core's capacity (more layers than `MAX_LAYERS`).
    Capacity,
    /// The tensor count in the header differs from the architecture's, or fewer records
    /// were found.
    TensorCount,
    /// A tensor record's shape differs from the one its architecture and hyper-parameters ask.
    Shape,
    /// A tensor record's kind (vector, f32 or int8 matrix) is not the expected one.
    Kind,
    /// A record runs past the end of the blob.
    Truncated,
    /// A reserved or padding byte is not zero.
    Padding,
    /// An int8 matrix has a scale that is not finite.
    Scale,
    /// Bytes follow the last tensor record.
    Trailing,
    /// The model was trained for another objective (flow matching or diffusion) than the
    /// sampler's generator needs (checked when sampling, not when parsing).
    Objective,
}

impl BlobError {
    /// What failed, in a few words.
    pub const fn reason(self) -> &'static str {
        match self {
            BlobError::Magic => "bad magic (not a model blob)",
            BlobError::Version => "unsupported format version",
            BlobError::Length => "length field does not match the blob's size (truncated or extended)",
            BlobError::Checksum => "checksum mismatch (corrupt)",
            BlobError::Format => "unknown weight format",
            BlobError::Architecture => "unknown or unexpected architecture",
            BlobError::Hyperparameters => "hyper-parameters out of range",
            BlobError::Capacity => "model larger than the core's capacity",
            BlobError::TensorCount => "wrong number of tensors",
            BlobError::Shape => "a tensor has the wrong shape",
            BlobError::Kind => "a tensor has the wrong kind",
            BlobError::Truncated => "a tensor runs past the end",
            BlobError::Padding => "non-zero padding byte",
            BlobError::Scale => "non-finite int8 scale",
            BlobError::Trailing => "bytes after the last tensor",
            BlobError::Objective => "trained for another objective (flow or diffusion) than the sampler needs",
        }
    }
}

impl fmt::Display for BlobError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.reason())
    }
}

impl core::error::Error for BlobError {}

impl From<BlobError> for Error {
    fn from(e: BlobError) -> Self {
        Error::InvalidModel(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    extern crate std;
    use std::string::ToString;

    #[test]
    fn planning_errors_carry_the_field_or_the_blob_check_that_failed() {
        let e = Error::from(ConfigError::ColdSchedule);
        assert_eq!(e, Error::InvalidConfig(ConfigError::ColdSchedule));
        let s = e.to_string();
        assert!(s.starts_with("invalid configuration: sampler.cold_schedule: needs at least 2"), "{s}");
        let e = Error::from(BlobError::Checksum);
        assert_eq!(e, Error::InvalidModel(BlobError::Checksum));
        let s = e.to_string();
        assert!(s.starts_with("invalid model blob: "), "{s}");
        assert!(s.len() > "invalid model blob: ".len(), "{s}");
    }
}
