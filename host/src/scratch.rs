//! Scratch directories that clean up after themselves, for this workspace's tests.
//!
//! Every test that writes files (suites, CSVs, checkpoints, reports) takes a [`ScratchDir`]
//! instead of joining a name onto [`std::env::temp_dir`] by hand: the directory is unique per
//! process, name and call, starts empty, and is removed when the guard drops, so that repeated
//! test runs leave nothing behind in `/tmp`. When the guard drops during a panic (a failing
//! test) the directory is kept and its path printed, so the files can be inspected.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// An empty directory under the system temporary directory, removed on drop (see the module
/// documentation). Dereferences to its path.
#[derive(Debug)]
pub struct ScratchDir {
    path: PathBuf,
}

/// Distinguishes scratch directories of one name made in one process.
static NEXT: AtomicUsize = AtomicUsize::new(0);

impl ScratchDir {
    /// Creates `$TMPDIR/flowmppi-<name>-<pid>-<n>`, empty.
    ///
    /// # Errors
    /// When the directory cannot be created.
    pub fn new(name: &str) -> std::io::Result<Self> {
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!("flowmppi-{name}-{}-{n}", std::process::id()));
        // A directory of that name can only be left from an earlier process with the same pid.
        if path.exists() {
            std::fs::remove_dir_all(&path)?;
        }
        std::fs::create_dir_all(&path)?;
        Ok(Self { path })
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `self.path().join(rel)`.
    pub fn join(&self, rel: impl AsRef<Path>) -> PathBuf {
        self.path.join(rel)
    }
}

impl std::ops::Deref for ScratchDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for ScratchDir {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept {} for inspection (the test failed)", self.path.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_scratch_dir_is_fresh_and_goes_when_dropped() {
        let a = ScratchDir::new("scratch-test").unwrap();
        let b = ScratchDir::new("scratch-test").unwrap();
        assert_ne!(a.path(), b.path(), "one name, two directories");
        std::fs::create_dir_all(a.join("x/y")).unwrap();
        std::fs::write(a.join("x/y/z.txt"), "z").unwrap();
        assert_eq!(std::fs::read_dir(b.path()).unwrap().count(), 0, "starts empty");
        let (pa, pb) = (a.path().to_path_buf(), b.path().to_path_buf());
        drop(a);
        drop(b);
        assert!(!pa.exists() && !pb.exists(), "removed with their contents");
    }

    #[test]
    fn a_failing_test_keeps_its_files() {
        let kept = std::thread::spawn(|| {
            let d = ScratchDir::new("scratch-panic").unwrap();
            std::fs::write(d.join("f"), "f").unwrap();
            let p = d.path().to_path_buf();
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(move || {
                let _d = d;
                panic!("deliberate panic: a ScratchDir dropped while unwinding");
            }));
            assert!(r.is_err());
            p
        })
        .join()
        .unwrap();
        assert!(kept.join("f").exists(), "kept while panicking");
        std::fs::remove_dir_all(&kept).unwrap();
    }
}
