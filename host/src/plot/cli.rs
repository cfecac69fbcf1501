//! `flowmppi plot`.

/// Arguments of `flowmppi plot`.
#[derive(clap::Args, Debug)]
pub struct PlotArgs {}

/// Runs `flowmppi plot`.
pub fn run(_a: PlotArgs) -> anyhow::Result<()> {
    anyhow::bail!("plot is not built yet")
}
