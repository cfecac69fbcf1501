//! `flowmppi data …` end to end: build-suite from a Social-GAN file, suite-info, errors, and
//! build-train on the real data when it is present.

use flowmppi_host::scratch::ScratchDir;
use std::process::Command;

fn flowmppi(args: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_flowmppi")).args(args).output().expect("runs");
    (o.status.success(), format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr)))
}

#[test]
fn build_suite_replay_and_info() {
    let dir = ScratchDir::new("data-cli").unwrap();
    let mut body = String::new();
    for f in (0..=300).step_by(10) {
        let t = f as f64 * 0.04;
        for (id, x, y) in [(1, t, 0.0), (2, 4.0, -5.0 + t), (3, 6.0, 5.0 - t), (4, 2.0 + 0.1 * t, 3.0 - 0.5 * t)] {
            body.push_str(&format!("{f}\t{id}\t{x:.3}\t{y:.3}\n"));
        }
    }
    let src = dir.join("synthetic.txt");
    std::fs::write(&src, body).unwrap();
    let out = dir.join("synthetic.suite");
    let (ok, text) = flowmppi(&[
        "data",
        "build-suite",
        "--env",
        "replay",
        "--data",
        src.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    assert!(text.contains("synthetic:") && text.contains("candidates"), "{text}");
    let (ok, info) = flowmppi(&["data", "suite-info", out.to_str().unwrap()]);
    assert!(ok && info.contains("scenarios"), "{info}");
    // A malformed source line is reported with file and line.
    std::fs::write(&src, "0\t1\t0\t0\n10\t1\tx\t0\n").unwrap();
    let (ok, text) = flowmppi(&[
        "data",
        "build-suite",
        "--env",
        "replay",
        "--data",
        src.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok && text.contains("synthetic.txt:2:"), "{text}");
}

#[test]
fn build_train_on_real_data() {
    let Some(d) = flowmppi_host::test_data_dir() else { return };
    let dir = ScratchDir::new("data-cli-train").unwrap();
    let out = dir.join("train.bin");
    let (ok, text) = flowmppi(&["data", "build-train", "--data", d.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(ok, "{text}");
    println!("{text}");
    let ws = flowmppi_host::data::windows::read_windows(&out).unwrap();
    assert!(text.contains(&format!("total: {} windows", ws.len())), "{text}");
    assert!(ws.len() > 10_000);
}
