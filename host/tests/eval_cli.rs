//! `flowmppi eval` rejects bad input with an error message and a non-zero exit, no panic.

use flowmppi_host::scratch::ScratchDir;
use std::process::Command;

fn eval(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_flowmppi")).arg("eval").args(args).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn bad_arguments_are_errors() {
    let dir = ScratchDir::new("eval-cli").unwrap();
    let out = dir.join("x.csv");
    let out = out.to_str().unwrap();
    let base = ["--dynamics", "unicycle", "--out", out];
    let cases: &[(&[&str], &str)] = &[
        (&["--env", "sfm", "--planner", "no-such-planner"], "unknown planner"),
        (&["--env", "sfm", "--planner", "mppi", "--scenarios", "0"], "--scenarios"),
        (&["--env", "sfm", "--planner", "mppi", "--threads", "0"], "--threads"),
        (&["--env", "sfm", "--planner", "mppi", "--deadline-ms", "0"], "--deadline-ms"),
        (&["--env", "moon", "--planner", "mppi"], "moon"),
    ];
    for (args, msg) in cases {
        let mut a: Vec<&str> = args.to_vec();
        a.extend_from_slice(&base);
        let (ok, err) = eval(&a);
        assert!(!ok, "{a:?} should fail");
        assert!(err.contains(msg), "{a:?}: {err}");
        assert!(!err.contains("panicked"), "{a:?}: {err}");
    }
}

#[test]
fn replay_needs_its_file() {
    let dir = ScratchDir::new("eval-cli-replay").unwrap();
    let out = dir.join("x.csv");
    let out = out.to_str().unwrap();
    let base = ["--dynamics", "unicycle", "--planner", "mppi", "--out", out];
    let cases: &[(&[&str], &str)] = &[
        (&["--env", "ucy"], "--suite"),
        (&["--env", "sdd"], "--suite"),
        (&["--env", "replay"], "--data"),
        (&["--env", "ucy", "--suite", "/nonexistent/suite.txt"], "/nonexistent/suite.txt"),
        (&["--env", "replay", "--data", "/nonexistent/sgan.txt"], "/nonexistent/sgan.txt"),
    ];
    for (args, msg) in cases {
        let mut a: Vec<&str> = args.to_vec();
        a.extend_from_slice(&base);
        let (ok, err) = eval(&a);
        assert!(!ok, "{a:?} should fail");
        assert!(err.contains(msg), "{a:?}: {err}");
        assert!(!err.contains("panicked"), "{a:?}: {err}");
    }
}

/// An output that cannot be written fails before any scenario runs (300 of them here).
#[test]
fn an_unwritable_output_fails_at_once() {
    let (ok, err) =
        eval(&["--env", "sfm", "--dynamics", "unicycle", "--planner", "cfm-mppi-star", "--out", "/nonexistent/x.csv"]);
    assert!(!ok && err.contains("cannot create /nonexistent/x.csv"), "{err}");
    assert!(!err.contains("scenarios"), "no scenario ran: {err}");
}

/// Arguments of a small, fast MPPI run of `n` scenarios into `out` (no timing columns, so
/// the file is the same from run to run).
fn small_run(out: &str, n: &str) -> Vec<String> {
    ["--env", "sfm", "--dynamics", "unicycle", "--planner", "mppi", "--scenarios", n, "--threads", "1"]
        .iter()
        .map(|s| s.to_string())
        .chain(["--set", "mppi.samples=64", "--no-timing", "--out", out].iter().map(|s| s.to_string()))
        .collect()
}

fn journal_rows(path: &std::path::Path) -> usize {
    std::fs::read_to_string(path).map(|t| t.lines().count().saturating_sub(1)).unwrap_or(0)
}

/// Waits until the journal holds at least `rows` rows, then sends `signal` to the run.
fn stop_after(child: &mut std::process::Child, journal: &std::path::Path, rows: usize, signal: &str) {
    let t0 = std::time::Instant::now();
    while journal_rows(journal) < rows {
        assert!(t0.elapsed().as_secs() < 120, "the run wrote no rows");
        assert!(child.try_wait().unwrap().is_none(), "the run ended before it was stopped");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let ok = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap().success();
    assert!(ok, "kill {signal}");
}

/// A run killed mid-way (SIGKILL, with half a row written) and resumed gives the file an
/// uninterrupted run gives, byte for byte; Ctrl-C (SIGINT) stops it with a valid journal.
#[test]
fn a_killed_run_resumes_to_the_same_file() {
    let dir = ScratchDir::new("eval-resume").unwrap();
    let bin = env!("CARGO_BIN_EXE_flowmppi");
    // Enough scenarios (a few ms each) that the signals below land before the run ends.
    const N: usize = 60;
    let whole = dir.join("whole.csv");
    let st = Command::new(bin).arg("eval").args(small_run(whole.to_str().unwrap(), &N.to_string())).output().unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    assert!(!dir.join("whole.csv.partial").exists(), "the journal is removed at the end");

    let out = dir.join("resumed.csv");
    let journal = dir.join("resumed.csv.partial");
    let args = small_run(out.to_str().unwrap(), &N.to_string());
    let mut child = Command::new(bin).arg("eval").args(&args).stderr(std::process::Stdio::null()).spawn().unwrap();
    stop_after(&mut child, &journal, 3, "-KILL");
    let _ = child.wait();
    assert!(!out.exists(), "no output file before the run ends");
    // A kill in the middle of writing a row: half a line at the end.
    let mut text = std::fs::read_to_string(&journal).unwrap();
    text.push_str("7,sfm,unicy");
    std::fs::write(&journal, &text).unwrap();

    // Starting afresh over an interrupted run is refused; --resume continues it.
    let fresh = Command::new(bin).arg("eval").args(&args).output().unwrap();
    let err = String::from_utf8_lossy(&fresh.stderr);
    assert!(!fresh.status.success() && err.contains("--resume"), "{err}");
    let mut child =
        Command::new(bin).arg("eval").args(&args).arg("--resume").stderr(std::process::Stdio::piped()).spawn().unwrap();
    stop_after(&mut child, &journal, 6, "-INT");
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("interrupted") && err.contains("--resume"), "{err}");
    let kept = journal_rows(&journal);
    assert!((6..N).contains(&kept), "{kept} rows kept");
    let mut rd = csv::Reader::from_path(&journal).unwrap();
    let width = rd.headers().unwrap().len();
    assert_eq!(rd.records().map(|r| r.unwrap().len()).filter(|&n| n == width).count(), kept, "a valid CSV");

    let done = Command::new(bin).arg("eval").args(&args).arg("--resume").output().unwrap();
    let err = String::from_utf8_lossy(&done.stderr);
    assert!(done.status.success() && err.contains("resuming"), "{err}");
    assert!(!journal.exists());
    assert_eq!(std::fs::read(&whole).unwrap(), std::fs::read(&out).unwrap(), "resumed = uninterrupted");

    // A journal of another run is refused, naming what differs.
    std::fs::write(&journal, text.replace(",mppi,", ",cfm,")).unwrap();
    let other = Command::new(bin).arg("eval").args(&args).arg("--resume").output().unwrap();
    let err = String::from_utf8_lossy(&other.stderr);
    assert!(!other.status.success() && err.contains("another run") && err.contains("planner"), "{err}");
}
