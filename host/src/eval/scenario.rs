//! Which environment a scenario index builds: the social-force crowd (with or without
//! observation noise) or a dataset replay suite.

use crate::data::suite::{self, Suite};
use crate::env::replay::ReplayEnv;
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
    /// Replay only: the observed velocity of an agent is its backward difference over up to
    /// this many steps of 0.1 s of unbroken track (a tracker smoothing over `N·0.1` s), instead
    /// of the last step alone. 1, the default, is the reported protocol.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..=40))]
    pub replay_velocity_window: u16,
}

/// The label of a replay environment: `name` itself with the reported velocity window (1),
/// `name-vwK` with a window of K steps, so that results never mix the two.
pub fn replay_label(name: &'static str, velocity_window: usize) -> &'static str {
    if velocity_window <= 1 {
        name
    } else {
        // One label per environment for the whole process: leaked, like the model blob.
        Box::leak(format!("{name}-vw{velocity_window}").into_boxed_str())
    }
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
        /// Steps the observed velocities are differenced over at most
        /// ([`ReplayEnv::with_velocity_window`](crate::env::replay::ReplayEnv::with_velocity_window)).
        velocity_window: usize,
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
    /// A missing flag, a missing or unreadable file, a velocity window with a crowd.
    pub fn from_args(a: &EnvArgs) -> Result<Self> {
        let velocity_window = usize::from(a.replay_velocity_window);
        let replay = matches!(a.env, EnvKind::Ucy | EnvKind::Sdd | EnvKind::Replay);
        if velocity_window > 1 && !replay {
            bail!(
                "--replay-velocity-window applies to the replay environments (ucy, sdd, replay), not --env {}",
                a.env.name()
            );
        }
        let name = replay_label(a.env.name(), velocity_window);
        let read = |p: &PathBuf| -> Result<Self> {
            let s = suite::read_suite(p).with_context(|| format!("reading suite {}", p.display()))?;
            Ok(Self::Replay { name, suite: Arc::new(s), velocity_window })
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
                    Ok(Self::Replay { name, suite: Arc::new(s), velocity_window })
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
            EnvSource::Replay { suite, velocity_window, .. } => match suite.scenarios.get(i) {
                Some(s) => Ok(Box::new(ReplayEnv::with_velocity_window(s.clone(), *velocity_window))),
                None => bail!("scenario {i} is past the end of {}", self.name()),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A velocity window is a replay setting: asked of a crowd it is an error that names the
    /// flag, not a label that claims a smoothing that never happens.
    #[test]
    fn a_velocity_window_on_a_crowd_is_an_error() {
        let args = |env, w| EnvArgs { env, suite: None, data: None, replay_velocity_window: w };
        let e = EnvSource::from_args(&args(EnvKind::Sfm, 4)).unwrap_err().to_string();
        assert!(e.contains("--replay-velocity-window") && e.contains("sfm"), "{e}");
        assert!(EnvSource::from_args(&args(EnvKind::SfmNoisy, 2)).is_err());
        assert_eq!(EnvSource::from_args(&args(EnvKind::Sfm, 1)).unwrap().name(), "sfm");
        assert_eq!(replay_label("sdd", 1), "sdd");
        assert_eq!(replay_label("sdd", 4), "sdd-vw4");
    }
}
