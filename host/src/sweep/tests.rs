use super::reuse::read_points;
use super::*;

#[test]
fn values_split_at_top_level_commas() {
    assert_eq!(split_values("0.5,1, 1.5"), vec!["0.5", "1", "1.5"]);
    assert_eq!(split_values("[0.1, 0.3],[1.0]"), vec!["[0.1, 0.3]", "[1.0]"]);
    assert_eq!(split_values("\"a,b\",c"), vec!["\"a,b\"", "c"]);
    let a = parse_axis("cost.goal_weight+cost.terminal_weight=0.1,0.6").unwrap();
    assert_eq!(a.keys, vec!["cost.goal_weight", "cost.terminal_weight"]);
    assert_eq!(a.values, vec!["0.1", "0.6"]);
    for bad in ["nothing", "=1", "a+=1", "a=1,,2"] {
        assert!(parse_axis(bad).is_err(), "{bad}");
    }
}

#[test]
fn grid_is_the_cartesian_product_first_axis_slowest() {
    let a = parse_axis("a=1,2").unwrap();
    let b = parse_axis("b+c=x,y,z").unwrap();
    let g = grid(&[a, b]);
    assert_eq!(g.len(), 6);
    assert_eq!(g[0], vec!["a=1", "b=x", "c=x"]);
    assert_eq!(g[5], vec!["a=2", "b=z", "c=z"]);
    assert_eq!(grid(&[]), vec![Vec::<String>::new()], "no axis: one point, the base");
}

#[test]
fn stats_count_rates_intervals_and_the_tail() {
    let row = |scenario, collision, reach_m| RowOutcome {
        scenario,
        collision,
        reach_m,
        min_dist_m: if scenario == 0 { f64::INFINITY } else { 1.0 },
        path_len_m: 8.0,
    };
    let rows = vec![row(0, true, 0.1), row(1, false, 0.4), row(2, false, 1.0), row(3, false, 3.0)];
    let s = PointStats::of(&rows);
    assert_eq!((s.n, s.collisions), (4, 1));
    assert_eq!(s.collision_pct.0, 25.0);
    assert!(s.collision_pct.1 < 25.0 && s.collision_pct.2 > 25.0);
    assert_eq!(s.reach_m, (1.125, 0.7));
    // sd of [0.1, 0.4, 1.0, 3.0] is 1.3048; half-width 1.96·1.3048/2.
    assert!((s.reach_ci95_m.1 - s.reach_m.0 - 1.96 * 1.304_8 / 2.0).abs() < 1e-3, "{:?}", s.reach_ci95_m);
    assert_eq!(s.reach_over_pct, (50.0, 25.0));
    assert_eq!(s.min_dist_path_m, (1.0, 8.0), "episodes without humans leave the mean alone");
}

/// A two-scenario plain-MPPI sweep on the double integrator (16 samples: fast) with the given
/// `--set` axes, writing to `out`.
fn small_mppi_sweep(out: PathBuf, set: &[&str]) -> SweepArgs {
    SweepArgs {
        env: vec!["sfm".into()],
        replay_velocity_window: 1,
        dynamics: vec![Dynamics::DoubleIntegrator],
        planner: vec!["mppi".into()],
        scenarios: 2,
        seed_offset: 3,
        planner_config: None,
        set: std::iter::once("mppi.samples=16").chain(set.iter().copied()).map(String::from).collect(),
        variant: vec![],
        model: None,
        threads: Some(1),
        title: "t".into(),
        out,
        shard: None,
        merge: false,
        reuse: vec![],
    }
}

#[test]
fn a_small_sweep_runs_once_resumes_and_shares_identical_points() {
    let dir = crate::scratch::ScratchDir::new("sweep").unwrap();
    let args = || small_mppi_sweep(dir.to_path_buf(), &["sampler.w_safe_scale=1,2", "cost.goal_weight=0.1,0.6"]);
    run(args()).unwrap();
    let points = std::fs::read_to_string(dir.join("points.csv")).unwrap();
    assert_eq!(points.lines().count(), 1 + 4, "four points");
    let runs: Vec<_> = std::fs::read_dir(dir.join("runs")).unwrap().map(|e| e.unwrap().path()).collect();
    assert_eq!(runs.len(), 2, "MPPI ignores the sampler weight: two distinct runs, not four");
    let stamp = |p: &Path| std::fs::metadata(p).unwrap().modified().unwrap();
    let before: Vec<_> = runs.iter().map(|p| stamp(p)).collect();
    run(args()).unwrap();
    let after: Vec<_> = runs.iter().map(|p| stamp(p)).collect();
    assert_eq!(before, after, "a rerun reuses finished runs");
    assert_eq!(std::fs::read_to_string(dir.join("points.csv")).unwrap(), points, "and gives the same table");
    let svg = std::fs::read_to_string(dir.join("front.svg")).unwrap();
    assert!(svg.contains("sfm / double-integrator") && svg.contains("CFM-MPPI*"));
    // A run file reads back the rows the runner wrote.
    let rows = read_outcomes(&runs[0]).unwrap();
    assert_eq!(rows.iter().map(|r| r.scenario).collect::<Vec<_>>(), vec![3, 4]);
    // Variants cross the grid: two variants (one that MPPI reads, one it does not) × four.
    let mut v = args();
    v.variant = vec![String::new(), "cost.smooth_weight=0.2; sampler.goal_weight=0.5".into()];
    run(v).unwrap();
    let points = std::fs::read_to_string(dir.join("points.csv")).unwrap();
    assert_eq!(points.lines().count(), 1 + 8, "eight points");
    assert!(points.contains("\"cost.smooth_weight=0.2;sampler.goal_weight=0.5;mppi.samples=16;"), "{points}");
    assert_eq!(std::fs::read_dir(dir.join("runs")).unwrap().count(), 4, "the first variant's two runs, and two new");
    // Two shards into their own directories, their runs copied into a third, merged: the
    // same outputs as the unsharded run, byte for byte.
    let sharded = |i: usize| {
        let mut s = args();
        let out = dir.join(format!("shard{i}"));
        s.out = out.clone();
        s.shard = Some(format!("{i}/2"));
        run(s).unwrap();
        out
    };
    let (s0, s1) = (sharded(0), sharded(1));
    let merged = dir.join("merged");
    std::fs::create_dir_all(merged.join("runs")).unwrap();
    for s in [&s0, &s1] {
        assert!(!s.join("points.csv").exists(), "a shard writes no outputs");
        for e in std::fs::read_dir(s.join("runs")).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), merged.join("runs").join(e.file_name())).unwrap();
        }
    }
    assert_eq!(std::fs::read_dir(s0.join("runs")).unwrap().count(), 1, "each shard ran one of the two runs");
    let mut m = args();
    m.out = merged.clone();
    m.merge = true;
    run(m).unwrap();
    let mut whole = args();
    whole.out = dir.join("whole");
    run(whole).unwrap();
    for f in ["points.csv", "summaries.txt", "front.svg"] {
        let (a, b) = (std::fs::read(merged.join(f)).unwrap(), std::fs::read(dir.join("whole").join(f)).unwrap());
        assert!(a == b, "{f}: merged shards differ from the unsharded run");
    }
    let mut missing = args();
    missing.out = s0.clone();
    missing.merge = true;
    assert!(format!("{:#}", run(missing).unwrap_err()).contains("is missing"));
    assert!(parse_shard("2/2").is_err() && parse_shard("x").is_err() && parse_shard("1/3").unwrap() == (1, 3));
    // A bad point fails before anything runs.
    let mut bad = args();
    bad.set.push("cost.beta=1,-1".into());
    let e = format!("{:#}", run(bad).unwrap_err());
    assert!(e.contains("cost.beta"), "{e}");
}

#[test]
fn reused_points_stand_for_runs_that_are_not_kept() {
    let dir = crate::scratch::ScratchDir::new("sweep-reuse").unwrap();
    let args = |out: &str, w: &str| small_mppi_sweep(dir.join(out), &[&format!("cost.goal_weight={w}")]);
    run(args("first", "0.1,0.6")).unwrap();
    let first = dir.join("first/points.csv");
    let count = |out: &str| std::fs::read_dir(dir.join(out).join("runs")).map_or(0, |d| d.count());
    // The same points elsewhere with the first's points.csv: nothing runs, and the table is
    // the first's, byte for byte; --merge accepts the reused runs as present.
    run(SweepArgs { reuse: vec![first.clone()], ..args("second", "0.1,0.6") }).unwrap();
    assert_eq!(count("second"), 0, "every run reused");
    let table = std::fs::read_to_string(&first).unwrap();
    assert_eq!(std::fs::read_to_string(dir.join("second/points.csv")).unwrap(), table);
    run(SweepArgs { reuse: vec![first.clone()], merge: true, ..args("second", "0.1,0.6") }).unwrap();
    // A point the file does not name runs; the named one is still reused.
    run(SweepArgs { reuse: vec![first.clone()], ..args("third", "0.6,1.2") }).unwrap();
    assert_eq!(count("third"), 1, "only the new point ran");
    let third = std::fs::read_to_string(dir.join("third/points.csv")).unwrap();
    let row = |t: &str, i: usize| t.lines().nth(i).unwrap().split_once(',').unwrap().1.to_owned();
    assert_eq!(row(&third, 1), row(&table, 2), "cost.goal_weight=0.6 is the first sweep's second point");
    // A run file that exists wins over a reused row: a doctored row changes nothing.
    let doctored = dir.join("doctored.csv");
    let mut lines: Vec<String> = table.lines().map(str::to_owned).collect();
    let mut cols: Vec<String> = lines[2].split(',').map(str::to_owned).collect();
    cols[10] = "9.9999".into(); // reach_mean_m
    lines[2] = cols.join(",");
    std::fs::write(&doctored, lines.join("\n") + "\n").unwrap();
    run(SweepArgs { reuse: vec![doctored.clone()], ..args("first", "0.1,0.6") }).unwrap();
    assert_eq!(std::fs::read_to_string(&first).unwrap(), table);
    // Two different rows for one run, a bad field, a bad header: errors naming file and line.
    let e = format!("{:#}", read_points(&[&first, &doctored]).unwrap_err());
    assert!(e.contains("doctored.csv:3") && e.contains("two different rows"), "{e}");
    std::fs::write(&doctored, table.replacen(",0.", ",x0.", 1)).unwrap();
    let e = format!("{:#}", read_points(&[&doctored]).unwrap_err());
    assert!(e.contains("doctored.csv:2") && e.contains("is not a number"), "{e}");
    std::fs::write(&doctored, table.replacen("point,", "pt,", 1)).unwrap();
    assert!(format!("{:#}", read_points(&[&doctored]).unwrap_err()).contains("doctored.csv:1"));
}

/// A replay suite with a velocity window: labelled `NAME-vwK`, its identity says so (so that its
/// runs never share a key with window 1's), and window 1 keeps the plain label and identity.
#[test]
fn a_velocity_window_labels_the_replay_environment_and_its_runs() {
    let dir = crate::scratch::ScratchDir::new("sweep-window").unwrap();
    let p = dir.join("tiny.suite");
    let suite = crate::data::suite::Suite {
        name: "tiny".into(),
        rule: "none".into(),
        selection: "none".into(),
        candidates: 0,
        scenarios: vec![],
    };
    suite.write(&p).unwrap();
    let arg = format!("s={}", p.display());
    let one = parse_env(&arg, 1).unwrap();
    let four = parse_env(&arg, 4).unwrap();
    assert_eq!((one.name.as_str(), four.name.as_str()), ("s", "s-vw4"));
    assert_eq!(four.identity, format!("{};velocity_window=4", one.identity));
    assert!(matches!(four.source, EnvSource::Replay { velocity_window: 4, .. }));
    assert!(matches!(one.source, EnvSource::Replay { velocity_window: 1, .. }));
    assert!(parse_env("sfm", 4).is_ok_and(|e| e.name == "sfm"), "the crowds have no window");
}
