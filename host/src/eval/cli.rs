//! `flowmppi eval`.

/// Arguments of `flowmppi eval`.
#[derive(clap::Args, Debug)]
pub struct EvalArgs {}

/// Runs `flowmppi eval`.
pub fn run(_a: EvalArgs) -> anyhow::Result<()> {
    anyhow::bail!("eval is not built yet")
}
