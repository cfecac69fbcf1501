//! Pedestrian datasets: loaders, resampling to 10 Hz, training windows and replay suites.

pub mod cli;
pub mod windows;
