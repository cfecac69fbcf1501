//! Which environment a scenario index builds: the social-force crowd (with or without
//! observation noise) or a dataset replay suite.

use crate::data::suite::{self, Suite};
use crate::env::{Environment, SfmParams, SocialForceEnv};
use anyhow::{Context, Result, bail};
use std::path::PathBuf;
use std::sync::Arc;

/// The environment names of the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EnvKind {
    /// Social-force crowd, exact observations.
    Sfm,
    /// Social-force crowd, σ = 0.05 m noise on observed positions.
    SfmNoisy,
    /// Long episodes in the crowd: 400 steps, goals 10–20 m away ([`SfmParams::far`]); use
    /// it with a receding horizon (`--set horizon.mode=receding`).
    SfmFar,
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
            EnvKind::SfmFar => "sfm-far",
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
    /// Replay suite file (for `--env ucy|sdd|replay`; make one with `flowmppi data build-suite`).
    #[arg(long)]
    pub suite: Option<PathBuf>,
    /// Social-GAN-format trajectory file (for `--env replay` without `--suite`): a suite of
    /// `data::suite::SUITE_SIZE` (300) scenarios is built from it by the suite rule.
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
    /// The long-episode crowd; scenario `i` draws its goal and crowd from `i` ([`SfmParams::far`]).
    SfmFar,
    /// A dataset replay suite; scenario `i` is the suite's `i`-th scenario.
    Replay {
        /// `ucy`, `sdd` or `replay`.
        name: &'static str,
        /// The scenarios.
        suite: Arc<Suite>,
    },
}

impl EnvSource {
    /// The source the arguments describe.
    ///
    /// `--env ucy|sdd` read `--suite FILE`; `--env replay` reads `--suite FILE` or builds a
    /// suite of [`suite::SUITE_SIZE`] scenarios from the Social-GAN file `--data FILE` (always
    /// that size, whatever the number of scenarios asked, so that scenario `i` does not depend
    /// on `--scenarios` or `--seed-offset`).
    ///
    /// # Errors
    /// A missing flag, a missing or unreadable file.
    pub fn from_args(a: &EnvArgs) -> Result<Self> {
        let name = a.env.name();
        let read = |p: &PathBuf| -> Result<Self> {
            let s = suite::read_suite(p).with_context(|| format!("reading suite {}", p.display()))?;
            Ok(Self::Replay { name, suite: Arc::new(s) })
        };
        match a.env {
            EnvKind::Sfm => Ok(Self::Sfm { name, params: SfmParams::default() }),
            EnvKind::SfmNoisy => Ok(Self::Sfm { name, params: SfmParams::noisy() }),
            EnvKind::SfmFar => Ok(Self::SfmFar),
            EnvKind::Ucy | EnvKind::Sdd => match &a.suite {
                Some(p) => read(p),
                None => bail!(
                    "--env {name} needs --suite FILE (make one with `flowmppi data build-suite --env {name} --out FILE`)"
                ),
            },
            EnvKind::Replay => match (&a.suite, &a.data) {
                (Some(p), _) => read(p),
                (None, Some(d)) => {
                    let s = suite::build_suite_from_sgan_file(d, suite::SUITE_SIZE, &suite::SuiteRule::default())
                        .with_context(|| format!("building a replay suite from {}", d.display()))?;
                    Ok(Self::Replay { name, suite: Arc::new(s) })
                }
                (None, None) => bail!("--env replay needs --data FILE (Social-GAN format) or --suite FILE"),
            },
        }
    }

    /// The environment name.
    pub fn name(&self) -> &str {
        match self {
            EnvSource::Sfm { name, .. } | EnvSource::Replay { name, .. } => name,
            EnvSource::SfmFar => "sfm-far",
        }
    }

    /// How many scenarios exist (`None`: unbounded, any index is valid).
    pub fn scenario_count(&self) -> Option<usize> {
        match self {
            EnvSource::Sfm { .. } | EnvSource::SfmFar => None,
            EnvSource::Replay { suite, .. } => Some(suite.len()),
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
            EnvSource::SfmFar => Ok(Box::new(SocialForceEnv::new(SfmParams::far(i as u64), i as u64)?)),
            EnvSource::Replay { suite, .. } => match crate::env::replay::ReplayEnv::of_suite(suite, i) {
                Some(e) => Ok(Box::new(e)),
                None => bail!("scenario {i} is past the end of {}", self.name()),
            },
        }
    }
}
