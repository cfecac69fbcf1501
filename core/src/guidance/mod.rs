//! Stage 3 of a planning step: **guidance**. The prior's samples are bent, flow step by flow
//! step, by the gradients of a control-barrier-function safety reward and a goal reward.
//!
//! - [`reward`]: the rewards and their exact gradients, in the model's scaled,
//!   robot-relative frame ([`reward::GuidanceScene`]);
//! - [`sampler`]: reward-guided CFM sampling ([`sampler::GuidedSampler`], Algorithm 1 of the
//!   reference), cold or warm-started, under an anytime [`crate::budget::Budget`].

pub mod reward;
pub mod sampler;
