//! `flowmppi eval` rejects bad input with an error message and a non-zero exit, no panic.

use std::process::Command;

fn eval(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_flowmppi")).arg("eval").args(args).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn bad_arguments_are_errors() {
    let dir = std::env::temp_dir().join(format!("flowmppi-eval-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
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
    let dir = std::env::temp_dir().join(format!("flowmppi-eval-cli-r-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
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
