//! SVG figures: [`episode`] renders one closed-loop episode; [`cli`] is `flowmppi plot`;
//! [`step_times`] charts the per-step planning time of `flowmppi bench --episode`.

pub mod cli;
pub mod episode;
pub mod step_times;
