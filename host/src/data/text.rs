//! Line and number parsing shared by the text loaders: CRLF, tabs, runs of spaces and a
//! missing final newline are all accepted; errors name the file and the 1-based line.

use anyhow::{Context, Result, anyhow, bail};
use std::path::Path;

/// Reads `path` as text (ASCII/UTF-8); the error names the file.
pub(crate) fn read(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    String::from_utf8(bytes).map_err(|e| anyhow!("{}: not UTF-8 text ({e})", path.display()))
}

/// The non-blank lines of `text` as `(1-based line number, line without "\r")`.
pub(crate) fn lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.split('\n')
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
        .filter(|(_, l)| !l.trim().is_empty())
}

/// Parses the whitespace-separated token `tok` (column `col`, 1-based) as a finite `f64`.
pub(crate) fn num(path: &Path, line: usize, col: usize, tok: &str) -> Result<f64> {
    match tok.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => bail!("{}:{line}: column {col} is not finite: {tok:?}", path.display()),
        Err(_) => bail!("{}:{line}: column {col} is not a number: {tok:?}", path.display()),
    }
}

/// Parses a token that must hold an integer, possibly written as a float (`"12.0"`,
/// `"1.2000000e+01"`).
pub(crate) fn int(path: &Path, line: usize, col: usize, tok: &str) -> Result<i64> {
    if let Ok(v) = tok.parse::<i64>() {
        return Ok(v);
    }
    let v = num(path, line, col, tok)?;
    if v.fract() != 0.0 || v.abs() > 9.0e15 {
        bail!("{}:{line}: column {col} should be an integer: {tok:?}", path.display());
    }
    Ok(v as i64)
}

/// Splits `line` into exactly `n` tokens (or at least `n` when `at_least`).
pub(crate) fn tokens<'a>(path: &Path, line_no: usize, line: &'a str, n: usize, at_least: bool) -> Result<Vec<&'a str>> {
    let t: Vec<&str> = line.split_whitespace().collect();
    if t.len() < n || (!at_least && t.len() != n) {
        bail!(
            "{}:{line_no}: expected {}{n} columns, found {}: {:?}",
            path.display(),
            if at_least { "at least " } else { "" },
            t.len(),
            line
        );
    }
    Ok(t)
}

/// Test helper: writes `content` to a fresh file `name` in a per-test temporary directory,
/// which is removed with the returned guard.
#[cfg(test)]
pub(crate) fn temp_file(test: &str, name: &str, content: &[u8]) -> TempFile {
    let dir = crate::scratch::ScratchDir::new(&format!("data-{test}")).expect("temp dir");
    let path = dir.join(name);
    std::fs::write(&path, content).expect("temp file");
    TempFile { path, _dir: dir }
}

/// A file of [`temp_file`]: dereferences to its path; its directory goes when it drops.
#[cfg(test)]
pub(crate) struct TempFile {
    path: std::path::PathBuf,
    _dir: crate::scratch::ScratchDir,
}

#[cfg(test)]
impl std::ops::Deref for TempFile {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
impl AsRef<Path> for TempFile {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}
