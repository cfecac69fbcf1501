//! `flowmppi eval` rejects bad input with an error message and a non-zero exit, no panic.

use std::process::Command;

fn eval(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_flowmppi")).arg("eval").args(args).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn bad_arguments_are_errors() {
    let dir = std::env::temp_dir().join(format!("flowmppi-eval-cli-{}", std::process::id()));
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
