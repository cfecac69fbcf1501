//! `flowmppi data …` subcommands.

use clap::Subcommand;

/// Dataset subcommands.
#[derive(Subcommand, Debug)]
pub enum DataCommand {}

/// Runs a `data` subcommand.
pub fn run(c: DataCommand) -> anyhow::Result<()> {
    match c {}
}
