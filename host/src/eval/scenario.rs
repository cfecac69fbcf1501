//! Which environment a scenario index builds: the social-force crowd (with or without
//! observation noise) or a dataset replay suite.

use crate::env::{Environment, SfmParams, SocialForceEnv};
use anyhow::{Result, bail};
use std::path::PathBuf;

/// The environment names of the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EnvKind {
    /// Social-force crowd, exact observations.
    Sfm,
    /// Social-force crowd, σ = 0.05 m noise on observed positions.
    SfmNoisy,
    /// UCY replay suite (`--suite FILE`).
    Ucy,
    /// SDD replay suite (`--suite FILE`).
    Sdd,
    /// Replay of a Social-GAN-format file (`--data FILE`).
    Replay,
}

impl EnvKind {
    /// The name used on command lines and in results.
    pub const fn name(self) -> &'static str {
        match self {
            EnvKind::Sfm => "sfm",
            EnvKind::SfmNoisy => "sfm-noisy",
            EnvKind::Ucy => "ucy",
            EnvKind::Sdd => "sdd",
            EnvKind::Replay => "replay",
        }
    }
}

/// The environment arguments shared by `flowmppi eval` and `flowmppi plot`.
#[derive(clap::Args, Debug, Clone)]
pub struct EnvArgs {
    /// Environment.
    #[arg(long, value_enum)]
    pub env: EnvKind,
    /// Replay suite file (for `--env ucy|sdd`).
    #[arg(long)]
    pub suite: Option<PathBuf>,
    /// Social-GAN-format trajectory file (for `--env replay`).
    #[arg(long)]
    pub data: Option<PathBuf>,
}

/// Builds the environment of each scenario index.
#[derive(Debug, Clone)]
pub enum EnvSource {
    /// The social-force crowd; scenario `i` seeds its crowd (and noise) with `i`.
    Sfm {
        /// `sfm` or `sfm-noisy`.
        name: &'static str,
        /// Crowd parameters.
        params: SfmParams,
    },
}

impl EnvSource {
    /// The source the arguments describe. `scenarios` is the number of scenarios wanted
    /// (used to size a suite built from `--data`).
    ///
    /// # Errors
    /// Missing or unreadable files, or environments not available in this build.
    pub fn from_args(a: &EnvArgs, _scenarios: usize) -> Result<Self> {
        match a.env {
            EnvKind::Sfm => Ok(Self::Sfm { name: "sfm", params: SfmParams::default() }),
            EnvKind::SfmNoisy => Ok(Self::Sfm { name: "sfm-noisy", params: SfmParams::noisy() }),
            EnvKind::Ucy | EnvKind::Sdd | EnvKind::Replay => {
                bail!("--env {} is not available yet: dataset replay is not wired into eval", a.env.name())
            }
        }
    }

    /// The environment name.
    pub fn name(&self) -> &str {
        match self {
            EnvSource::Sfm { name, .. } => name,
        }
    }

    /// How many scenarios exist (`None`: unbounded, any index is valid).
    pub fn scenario_count(&self) -> Option<usize> {
        match self {
            EnvSource::Sfm { .. } => None,
        }
    }

    /// The environment of scenario `i`, at time 0.
    ///
    /// # Errors
    /// An index past the end of a suite, or a crowd that cannot be drawn.
    pub fn build(&self, i: usize) -> Result<Box<dyn Environment>> {
        if let Some(n) = self.scenario_count()
            && i >= n
        {
            bail!("scenario {i} is past the end of the {} scenarios of {}", n, self.name());
        }
        match self {
            EnvSource::Sfm { params, .. } => Ok(Box::new(SocialForceEnv::new(*params, i as u64)?)),
        }
    }
}
