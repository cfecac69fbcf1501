//! Output files that survive: every command checks where it will write before it starts any
//! work, and writes through a temporary file renamed into place, so a path holds either its
//! old contents or the whole new file, never half of one.
//!
//! The temporary file of `dir/name` is `dir/name.tmp` ([`tmp_path`]); a command's journal of
//! finished rows (see `eval::journal`) is `dir/name.partial`.

use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::{Path, PathBuf};

/// `path` with `suffix` appended to its file name: `x/a.csv` → `x/a.csv.tmp`.
pub fn with_suffix(path: &Path, suffix: &str) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(suffix);
    path.with_file_name(name)
}

/// The temporary file [`write_atomic`] writes before renaming it onto `path`.
pub fn tmp_path(path: &Path) -> PathBuf {
    with_suffix(path, ".tmp")
}

/// Fails at once when `path` could not be written later: it is a directory, or its
/// directory does not exist or is not writable. Creates and removes [`tmp_path`]; leaves an
/// existing `path` alone. Call it before long work.
///
/// # Errors
/// The reason, naming `path`.
pub fn check_writable(path: &Path) -> Result<()> {
    if path.is_dir() {
        bail!("cannot write {}: it is a directory", path.display());
    }
    let tmp = tmp_path(path);
    std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", path.display()))?;
    let _ = std::fs::remove_file(&tmp);
    Ok(())
}

/// Creates the directory `dir` (and its parents) and checks that files can be made in it.
///
/// # Errors
/// The reason, naming `dir`.
pub fn check_dir_writable(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create directory {}", dir.display()))?;
    check_writable(&dir.join(".flowmppi-write-check"))
}

/// Writes the file at `path` atomically through `write`, which gets the temporary path
/// ([`tmp_path`]) to create (for libraries that save to a file name); renamed onto `path` once
/// `write` returned.
///
/// # Errors
/// `write`'s error, or the rename (the temporary file is removed then).
pub fn write_atomic_via(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let tmp = tmp_path(path);
    let result = write(&tmp).with_context(|| format!("writing {}", tmp.display())).and_then(|()| {
        std::fs::rename(&tmp, path).with_context(|| format!("cannot rename {} to {}", tmp.display(), path.display()))
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes the file at `path` atomically through `write`, which gets a buffered writer on
/// [`tmp_path`] (see [`write_atomic_via`]).
///
/// # Errors
/// `write`'s error, or the file cannot be created, flushed or renamed.
pub fn write_atomic_with(path: &Path, write: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
    write_atomic_via(path, |tmp| {
        let f = std::fs::File::create(tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        let mut w = std::io::BufWriter::new(f);
        write(&mut w)?;
        Ok(w.flush()?)
    })
}

/// Writes `bytes` to `path` atomically (see [`write_atomic_with`]).
///
/// # Errors
/// As [`write_atomic_with`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| Ok(w.write_all(bytes)?))
}

/// Ctrl-C handling for long runs: the first Ctrl-C asks the run to stop after the scenarios it
/// is running (their rows are kept), a second one exits at once (exit status 130); the
/// journal written so far stays valid either way.
pub mod interrupt {
    use std::sync::OnceLock;
    use std::sync::atomic::{AtomicBool, Ordering};

    static STOP: AtomicBool = AtomicBool::new(false);
    static INSTALLED: OnceLock<bool> = OnceLock::new();

    /// Installs the handler (once per process; later calls do nothing).
    pub fn install() {
        INSTALLED.get_or_init(|| {
            ctrlc::set_handler(|| {
                if STOP.swap(true, Ordering::SeqCst) {
                    std::process::exit(130);
                }
                eprintln!("\nstopping after the running scenarios (Ctrl-C again to quit now)");
            })
            .is_ok()
        });
    }

    /// The flag the handler sets.
    pub fn flag() -> &'static AtomicBool {
        &STOP
    }

    /// Whether a stop was asked for.
    pub fn requested() -> bool {
        STOP.load(Ordering::SeqCst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_paths_fail_before_work_and_good_ones_are_left_alone() {
        let dir = crate::scratch::ScratchDir::new("output").unwrap();
        assert!(check_writable(&dir.join("missing/x.csv")).is_err());
        let e = check_writable(&dir).unwrap_err().to_string();
        assert!(e.contains("is a directory"), "{e}");
        let p = dir.join("x.csv");
        std::fs::write(&p, "old").unwrap();
        check_writable(&p).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old", "the check does not touch the file");
        assert!(!tmp_path(&p).exists());
        // A failing writer leaves the old file and no temporary file.
        let r = write_atomic_with(&p, |w| {
            w.write_all(b"half")?;
            anyhow::bail!("disk on fire")
        });
        assert!(r.is_err());
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert!(!tmp_path(&p).exists());
        write_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        check_dir_writable(&dir.join("a/b")).unwrap();
        assert!(dir.join("a/b").is_dir());
    }
}
