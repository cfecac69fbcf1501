//! `flowmppi train`, `flowmppi export`, `flowmppi model-check`.

/// Arguments of `flowmppi train`.
#[derive(clap::Args, Debug)]
pub struct TrainArgs {}
/// Arguments of `flowmppi export`.
#[derive(clap::Args, Debug)]
pub struct ExportArgs {}
/// Arguments of `flowmppi model-check`.
#[derive(clap::Args, Debug)]
pub struct ModelCheckArgs {}

/// Runs `flowmppi train`.
pub fn train(_a: TrainArgs) -> anyhow::Result<()> {
    anyhow::bail!("train is not built yet")
}
/// Runs `flowmppi export`.
pub fn export(_a: ExportArgs) -> anyhow::Result<()> {
    anyhow::bail!("export is not built yet")
}
/// Runs `flowmppi model-check`.
pub fn model_check(_a: ModelCheckArgs) -> anyhow::Result<()> {
    anyhow::bail!("model-check is not built yet")
}
