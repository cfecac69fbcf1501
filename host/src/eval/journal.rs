//! The journal of an evaluation: every finished scenario's row is appended, as it finishes, to
//! `<out>.partial`, so an interrupted run (Ctrl-C, a kill, a crash, a failing scenario) keeps
//! what it did, and `--resume` carries on from it.
//!
//! - The journal is a valid CSV at every moment a row is not being written: the header of
//!   the output file, then rows in the order they finished. A kill in the middle of a row
//!   leaves one unterminated last line, which [`Journal::open`] drops on resume.
//! - When the run ends, [`Journal::finish`] writes the rows sorted by scenario to `<out>`
//!   (atomically) and removes the journal. A resumed run therefore gives the same file as an
//!   uninterrupted one, byte for byte when the timing columns are left out (`--no-timing`).
//! - A journal belongs to one run: `open` refuses one whose labels (environment, robot,
//!   planner, configuration and its hash, overrides), columns or scenario range differ, and
//!   refuses to start afresh over a journal unless told to resume.

use super::csv::{ParsedRow, RowLabels, columns, parse_row, row_fields, write_file};
use super::metrics::EpisodeMetrics;
use crate::output::with_suffix;
use anyhow::{Context, Result, bail, ensure};
use std::collections::BTreeMap;
use std::io::Write;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The journal file of output `out`: `out.partial`.
pub fn journal_path(out: &Path) -> PathBuf {
    with_suffix(out, ".partial")
}

/// An open journal; see the module docs.
#[derive(Debug)]
pub struct Journal<'l> {
    out: PathBuf,
    path: PathBuf,
    labels: RowLabels<'l>,
    timing: bool,
    file: Mutex<std::io::BufWriter<std::fs::File>>,
    resumed: BTreeMap<usize, EpisodeMetrics>,
}

impl<'l> Journal<'l> {
    /// Opens the journal of `out` for a run of `range` labelled `labels`, before any work, so
    /// that an output that cannot be written fails at once. With `resume`, the rows of an
    /// existing journal are kept ([`Journal::resumed`]); without it, an existing journal is
    /// an error (it holds an interrupted run).
    ///
    /// # Errors
    /// `out` cannot be written, a journal exists without `resume`, or the journal is from
    /// another run or has a bad row (file and line named).
    pub fn open(out: &Path, labels: RowLabels<'l>, timing: bool, resume: bool, range: Range<usize>) -> Result<Self> {
        crate::output::check_writable(out)?;
        let path = journal_path(out);
        let mut resumed = BTreeMap::new();
        let mut valid_len = 0;
        if path.exists() {
            ensure!(
                resume,
                "{} holds an interrupted run: pass --resume to continue it, or delete it to start again",
                path.display()
            );
            let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
            // Only whole lines count: a kill while a row was written leaves a partial last one.
            valid_len = text.rfind('\n').map_or(0, |i| i + 1);
            resumed = Self::read(&path, &text[..valid_len], labels, timing, &range)?;
        }
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .with_context(|| format!("cannot create {}", path.display()))?;
        file.set_len(valid_len as u64).with_context(|| format!("cannot write {}", path.display()))?;
        let mut w = std::io::BufWriter::new(file);
        if valid_len == 0 {
            let mut header = ::csv::Writer::from_writer(Vec::new());
            header.write_record(columns(timing))?;
            w.write_all(&header.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?)?;
            w.flush().with_context(|| format!("cannot write {}", path.display()))?;
        }
        Ok(Self { out: out.to_owned(), path, labels, timing, file: Mutex::new(w), resumed })
    }

    fn read(
        path: &Path,
        text: &str,
        labels: RowLabels<'_>,
        timing: bool,
        range: &Range<usize>,
    ) -> Result<BTreeMap<usize, EpisodeMetrics>> {
        let mut rd = ::csv::ReaderBuilder::new().has_headers(false).from_reader(text.as_bytes());
        let mut records = rd.records();
        let mut out = BTreeMap::new();
        let Some(header) = records.next() else { return Ok(out) };
        let header = header.with_context(|| format!("{}:1", path.display()))?;
        let want = columns(timing);
        ensure!(
            header.iter().eq(want.iter().copied()),
            "{}: its columns are not this run's ({}); the journal was written {} --no-timing",
            path.display(),
            header.iter().collect::<Vec<_>>().join(","),
            if timing { "with" } else { "without" }
        );
        let expect = [
            labels.env,
            labels.dynamics,
            labels.planner,
            &labels.config.name,
            &labels.config.sha256,
            &labels.config.sets,
        ];
        for (i, rec) in records.enumerate() {
            let at = format!("{}:{}", path.display(), i + 2);
            let rec = rec.with_context(|| at.clone())?;
            let ParsedRow { metrics, labels: got } = parse_row(&header, &rec, &at)?;
            for ((name, g), e) in
                ["env", "dynamics", "planner", "config", "config_sha256", "config_set"].iter().zip(&got).zip(expect)
            {
                if g != e {
                    bail!("{at}: {name} is {g:?} but this run's is {e:?}: the journal is from another run");
                }
            }
            ensure!(
                range.contains(&metrics.scenario),
                "{at}: scenario {} is outside this run's {}..{}",
                metrics.scenario,
                range.start,
                range.end
            );
            out.entry(metrics.scenario).or_insert(metrics);
        }
        Ok(out)
    }

    /// The scenarios the journal already holds (empty unless resumed).
    pub fn resumed(&self) -> &BTreeMap<usize, EpisodeMetrics> {
        &self.resumed
    }

    /// The journal's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends the row of one finished episode and flushes it to the file.
    ///
    /// # Errors
    /// I/O.
    pub fn append(&self, e: &EpisodeMetrics) -> Result<()> {
        let mut row = ::csv::Writer::from_writer(Vec::new());
        row.write_record(row_fields(self.labels, e, self.timing))?;
        let bytes = row.into_inner().map_err(|e| anyhow::anyhow!("{e}"))?;
        let mut f = self.file.lock().map_err(|_| anyhow::anyhow!("journal lock poisoned"))?;
        f.write_all(&bytes).and_then(|()| f.flush()).with_context(|| format!("cannot write {}", self.path.display()))
    }

    /// Ends the run: the resumed rows and `new` ones, sorted by scenario, go to the output
    /// file (atomically), and the journal is removed. Returns every episode's metrics.
    ///
    /// # Errors
    /// I/O; the journal stays then.
    pub fn finish(self, new: Vec<EpisodeMetrics>) -> Result<Vec<EpisodeMetrics>> {
        let mut all = self.resumed;
        for e in new {
            all.insert(e.scenario, e);
        }
        let all: Vec<EpisodeMetrics> = all.into_values().collect();
        write_file(&self.out, self.labels, &all, self.timing)?;
        drop(self.file);
        std::fs::remove_file(&self.path).with_context(|| format!("cannot remove {}", self.path.display()))?;
        Ok(all)
    }
}
