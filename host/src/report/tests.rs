use super::*;

fn tmp(name: &str) -> crate::scratch::ScratchDir {
    crate::scratch::ScratchDir::new(&format!("report-{name}")).unwrap()
}

/// A slice of the matrix small enough for a test: MPPI with 16 samples, two crowd cells.
fn args(out: &Path, config: &Path) -> ReportArgs {
    ReportArgs {
        planners: vec!["mppi".into()],
        envs: vec!["sfm".into(), "sfm-noisy".into()],
        dynamics: vec![Dynamics::DoubleIntegrator],
        scenarios: 2,
        seed_offset: 5,
        planner_config: Some(config.to_path_buf()),
        model: None,
        data: None,
        threads: Some(1),
        bench_iters: 0,
        readme: None,
        out: out.to_path_buf(),
        shard: None,
        merge: false,
        reuse: vec![],
    }
}

fn small_config(dir: &Path) -> PathBuf {
    let p = dir.join("small.toml");
    std::fs::write(&p, "extends = \"default\"\n[mppi]\nsamples = 16\n").unwrap();
    p
}

#[test]
fn a_sharded_report_merges_to_the_unsharded_one_and_fills_the_readme() {
    let root = tmp("shard");
    let cfg = small_config(&root);
    let readme = root.join("README.md");
    std::fs::write(&readme, format!("# Title\n\nbefore\n{README_BEGIN}\nstale\n{README_END}\nafter\n")).unwrap();

    let whole = root.join("whole");
    run(ReportArgs { readme: Some(readme.clone()), ..args(&whole, &cfg) }).unwrap();
    let report = std::fs::read_to_string(whole.join("report.md")).unwrap();
    let rows: Vec<&str> = report.lines().filter(|l| l.starts_with("| mppi |")).collect();
    assert_eq!(rows.len(), 2, "{report}");
    assert!(rows[0].starts_with("| mppi | sfm | double-integrator |"), "{}", rows[0]);
    assert!(rows[0].ends_with("| 31 / 0.55 |"), "the paper's MPPI point beside ours: {}", rows[0]);
    assert!(rows[1].starts_with("| mppi | sfm-noisy | double-integrator |") && rows[1].ends_with("| 33 / 0.55 |"));
    assert!(!report.contains("step ms") && !whole.join("fig7.svg").exists(), "no bench: no step times");
    assert!(whole.join("front.svg").exists() && whole.join("points.csv").exists());
    let md = std::fs::read_to_string(&readme).unwrap();
    assert!(md.starts_with("# Title\n\nbefore\n") && md.ends_with(&format!("{README_END}\nafter\n")), "{md}");
    assert!(!md.contains("stale") && md.contains("| sfm | double-integrator |") && md.contains("| 3 / 0.67 |"), "{md}");

    let sharded = root.join("sharded");
    for i in 0..2 {
        run(ReportArgs { shard: Some(format!("{i}/2")), ..args(&sharded, &cfg) }).unwrap();
        assert!(!sharded.join("report.md").exists(), "a shard writes no report");
    }
    run(ReportArgs { merge: true, ..args(&sharded, &cfg) }).unwrap();
    for f in ["report.md", "points.csv", "summaries.txt", "front.svg"] {
        assert_eq!(std::fs::read(whole.join(f)).unwrap(), std::fs::read(sharded.join(f)).unwrap(), "{f}");
    }
    // A merge with a run missing fails and names it.
    let lone = root.join("lone");
    run(ReportArgs { shard: Some("0/2".into()), ..args(&lone, &cfg) }).unwrap();
    let e = run(ReportArgs { merge: true, ..args(&lone, &cfg) }).unwrap_err().to_string();
    assert!(e.contains("is missing"), "{e}");
}

#[test]
fn step_times_come_from_bench_and_draw_fig7() {
    let root = tmp("bench");
    let cfg = small_config(&root);
    let out = root.join("out");
    run(ReportArgs { envs: vec!["sfm".into()], bench_iters: 1, ..args(&out, &cfg) }).unwrap();
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("| step ms |") && report.contains("## Time per step (Fig. 7)"), "{report}");
    let row = report.lines().find(|l| l.starts_with("| mppi | double-integrator |")).expect("timing row");
    let ms: Vec<f64> = row.split('|').filter_map(|c| c.trim().parse().ok()).collect();
    assert_eq!(ms.len(), 5, "{row}");
    assert!(
        ms.iter().all(|m| m.is_finite() && *m > 0.0) && ms[0] <= ms[1] && ms[1] <= ms[2] && ms[2] <= ms[3],
        "{row}"
    );
    let svg = std::fs::read_to_string(out.join("fig7.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("mppi double-integrator: median"), "{svg}");
}

#[test]
fn bad_arguments_fail_before_any_work() {
    let root = tmp("bad");
    let cfg = small_config(&root);
    let out = root.join("out");
    let e = run(ReportArgs { envs: vec!["mars".into()], ..args(&out, &cfg) }).unwrap_err().to_string();
    assert!(e.contains("\"mars\"") && e.contains("sdd-clear"), "{e}");
    let e = env_arg("ucy", &root, Some(Path::new("/nonexistent/data"))).unwrap_err();
    assert!(format!("{e:#}").contains("/nonexistent/data") && format!("{e:#}").contains("--data"), "{e:#}");
    // A README without markers fails at once, before any evaluation ran.
    let readme = root.join("README.md");
    std::fs::write(&readme, "# no markers\n").unwrap();
    let e = run(ReportArgs { readme: Some(readme), ..args(&out, &cfg) }).unwrap_err().to_string();
    assert!(e.contains("README.md") && e.contains(README_BEGIN), "{e}");
    assert!(!out.join("runs").read_dir().is_ok_and(|mut d| d.next().is_some()), "nothing ran");
}

#[test]
fn named_suites_and_their_rules() {
    let (d, r) = named_suite("ucy").unwrap();
    assert_eq!((d, r), ("ucy", SuiteRule::default()));
    let (d, r) = named_suite("sdd-clear").unwrap();
    assert_eq!((d, r.min_path_clearance, r.min_entry_clearance), ("sdd", 0.5, 0.0), "the committed clear rule");
    let (d, r) = named_suite("ucy-entry").unwrap();
    assert_eq!((d, r.min_path_clearance, r.min_entry_clearance), ("ucy", 0.5, 1.0));
    assert_eq!(r, SuiteRule { min_path_clearance: 0.5, min_entry_clearance: 1.0, ..SuiteRule::default() });
    for bad in ["eth", "ucy-", "ucy-entry-2", "sdd-clear ", "clear"] {
        assert!(named_suite(bad).is_none(), "{bad:?}");
    }
}

#[test]
fn section_replacement_keeps_the_rest_and_checks_the_markers() {
    let f = Path::new("R.md");
    let t = format!("a\n{README_BEGIN}\nold\n{README_END}\nb\n");
    assert_eq!(replace_section(&t, "new\n", f).unwrap(), format!("a\n{README_BEGIN}\nnew\n{README_END}\nb\n"));
    assert_eq!(replace_section(&t, "x", f).unwrap(), format!("a\n{README_BEGIN}\nx\n{README_END}\nb\n"));
    for bad in [
        "none".to_owned(),
        format!("{README_END}\n{README_BEGIN}\n"),
        format!("{README_BEGIN}\n{README_BEGIN}\n{README_END}\n"),
    ] {
        let e = replace_section(&bad, "x", f).unwrap_err().to_string();
        assert!(e.starts_with("R.md:"), "{e}");
    }
}
