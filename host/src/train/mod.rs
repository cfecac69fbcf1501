//! Training of the CFM velocity fields, export to the shipped blob format, model checks.

pub mod cli;
