//! SVG figures: [`episode`] renders one closed-loop episode; [`cli`] is `flowmppi plot`;
//! [`front`] draws the safety–progress front of `flowmppi sweep`; [`step_times`] charts the
//! per-step planning time of `flowmppi bench --episode`.

pub mod cli;
pub mod episode;
pub mod front;
pub mod step_times;
