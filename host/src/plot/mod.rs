//! SVG figures ([`axes`]: the ticks and grid lines they share): [`episode`] renders one closed-loop episode; [`cli`] is `flowmppi plot`;
//! [`front`] draws the safety–progress front of `flowmppi sweep`; [`step_times`] charts the
//! per-step planning time of `flowmppi bench --episode`; [`bars`] draws `flowmppi report`'s
//! time per step per planner (Fig. 7).

pub mod axes;
pub mod bars;
pub mod cli;
pub mod episode;
pub mod front;
pub mod step_times;
