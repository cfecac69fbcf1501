//! SVG figures: [`episode`] renders one closed-loop episode; [`cli`] is `flowmppi plot`.

pub mod cli;
pub mod episode;
