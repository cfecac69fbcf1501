//! Pedestrian datasets: loaders, resampling to 10 Hz, training windows and replay suites.
//!
//! Every loader returns [`Track`]s: one recorded agent each, with its samples as
//! `(t, [x, y])` in **seconds** and **metres** in the dataset's own world frame (the frame is
//! stated per loader). Loaders never panic on bad input: a malformed line is an error that
//! names the file and its 1-based line number. All text formats accept CRLF line endings,
//! tabs, runs of spaces and a missing final newline.
//!
//! One module per format: [`ewap`] (ETH/UCY `obsmat.txt`), [`sgan`] (Social-GAN tab files),
//! [`vsp`] (UCY Crowds-by-Example splines), [`sdd`] (Stanford Drone raw annotations and
//! `estimated_scales.yaml`), [`trajnet`] (SDD TrajNet split in metres). Then [`resample`]
//! (to `dt = 0.1 s`, never bridging long gaps), [`windows`] (agent-centric training windows
//! and their file), [`suite`] (replay scenarios and their file) and [`cli`].

pub mod cli;
pub mod ewap;
pub mod resample;
pub mod sdd;
pub mod sgan;
pub mod suite;
mod text;
pub mod trajnet;
pub mod vsp;
pub mod windows;

use std::collections::BTreeMap;
use std::fmt;

/// The kind of a recorded agent. ETH/UCY agents are all pedestrians; SDD labels them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum AgentLabel {
    /// A walking person.
    Pedestrian,
    /// A bicyclist (SDD "Biker").
    Biker,
    /// A skateboarder.
    Skater,
    /// A golf cart.
    Cart,
    /// A car.
    Car,
    /// A bus.
    Bus,
    /// Not labelled by the source (e.g. the TrajNet split, which is pedestrian-only by
    /// definition but carries no label column).
    Unknown,
}

impl AgentLabel {
    /// All labels, in their fixed order (used for counts and file codes).
    pub const ALL: [AgentLabel; 7] = [
        AgentLabel::Pedestrian,
        AgentLabel::Biker,
        AgentLabel::Skater,
        AgentLabel::Cart,
        AgentLabel::Car,
        AgentLabel::Bus,
        AgentLabel::Unknown,
    ];

    /// The label's name as SDD writes it (`"Pedestrian"`, `"Biker"`, …; `"Unknown"`).
    pub fn name(self) -> &'static str {
        match self {
            AgentLabel::Pedestrian => "Pedestrian",
            AgentLabel::Biker => "Biker",
            AgentLabel::Skater => "Skater",
            AgentLabel::Cart => "Cart",
            AgentLabel::Car => "Car",
            AgentLabel::Bus => "Bus",
            AgentLabel::Unknown => "Unknown",
        }
    }

    /// Parses a label name (exact, case-sensitive, without quotes); `None` when unknown.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|l| l.name() == s)
    }
}

impl fmt::Display for AgentLabel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One recorded agent: its id in the source file, its label and its samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// The agent's id as the source file writes it (ped_id, track_id or seg_id).
    pub id: i64,
    /// What kind of agent it is.
    pub label: AgentLabel,
    /// `(t, [x, y])`: time in seconds (from the source's frame 0) and position in metres,
    /// strictly increasing in `t`.
    pub samples: Vec<(f64, [f64; 2])>,
}

/// Rows and tracks of one loaded file, per label.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LoadCounts {
    /// Samples (kept rows) per label.
    pub rows: BTreeMap<AgentLabel, usize>,
    /// Tracks per label.
    pub tracks: BTreeMap<AgentLabel, usize>,
}

impl LoadCounts {
    /// Counts `tracks` by label.
    pub fn of(tracks: &[Track]) -> Self {
        let mut c = Self::default();
        for t in tracks {
            *c.rows.entry(t.label).or_default() += t.samples.len();
            *c.tracks.entry(t.label).or_default() += 1;
        }
        c
    }

    /// Total rows over all labels.
    pub fn total_rows(&self) -> usize {
        self.rows.values().sum()
    }

    /// Total tracks over all labels.
    pub fn total_tracks(&self) -> usize {
        self.tracks.values().sum()
    }
}

impl fmt::Display for LoadCounts {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} rows / {} tracks", self.total_rows(), self.total_tracks())?;
        if self.tracks.len() > 1 || self.tracks.keys().any(|l| *l != AgentLabel::Pedestrian) {
            let parts: Vec<String> = self
                .tracks
                .iter()
                .map(|(l, n)| format!("{l} {}/{}", self.rows.get(l).copied().unwrap_or(0), n))
                .collect();
            write!(f, " ({})", parts.join(", "))?;
        }
        Ok(())
    }
}

/// One parsed row: `(1-based line, agent id, label, t seconds, [x, y] metres)`.
pub(crate) type Row = (usize, i64, AgentLabel, f64, [f64; 2]);

/// Groups `(id, label, t, pos)` rows into tracks sorted by id, each sorted by time.
///
/// `rows` carries each row's 1-based line number for errors. A track whose rows disagree on
/// the label, or that has two rows at the same time (within 1e-9 s), is an error naming the
/// file and both lines: such a row would otherwise silently corrupt the track.
pub(crate) fn group_tracks(path: &std::path::Path, rows: Vec<Row>) -> anyhow::Result<Vec<Track>> {
    let mut by_id: BTreeMap<i64, Vec<Row>> = BTreeMap::new();
    for r in rows {
        by_id.entry(r.1).or_default().push(r);
    }
    let mut out = Vec::with_capacity(by_id.len());
    for (id, mut rs) in by_id {
        rs.sort_by(|a, b| a.3.total_cmp(&b.3).then(a.0.cmp(&b.0)));
        let label = rs[0].2;
        for w in rs.windows(2) {
            if w[1].2 != label {
                anyhow::bail!(
                    "{}:{}: agent {id} is labelled {} here but {} on line {}",
                    path.display(),
                    w[1].0,
                    w[1].2,
                    label,
                    rs[0].0
                );
            }
            if w[1].3 - w[0].3 < 1e-9 {
                anyhow::bail!(
                    "{}:{}: agent {id} has a second row at t = {} s (first on line {})",
                    path.display(),
                    w[1].0.max(w[0].0),
                    w[1].3,
                    w[1].0.min(w[0].0)
                );
            }
        }
        out.push(Track { id, label, samples: rs.into_iter().map(|(_, _, _, t, p)| (t, p)).collect() });
    }
    Ok(out)
}
