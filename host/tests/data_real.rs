//! Checks on the real pedestrian data (found by [`flowmppi_host::test_data_dir`]). Each test
//! prints a message and passes when the data is absent, so the suite still runs on a machine
//! without it, except in CI, where missing data fails.

use flowmppi_host::data::{AgentLabel, LoadCounts, ewap, resample, sdd, sgan, suite, vsp, windows};
use std::path::PathBuf;

fn data_dir() -> Option<PathBuf> {
    flowmppi_host::test_data_dir()
}

fn median_speed(tracks: &[flowmppi_host::data::Track]) -> f64 {
    let mut v: Vec<f64> = resample::resample_all(tracks, resample::DT, resample::MAX_GAP)
        .iter()
        .flat_map(|p| {
            p.pos.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) / resample::DT).collect::<Vec<_>>()
        })
        .collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// ETH timing: with 0.4 s per obsmat row the median walking speed of eth and of hotel is a
/// normal 1.0–1.6 m/s; with the sgan copy's usual 0.4 s per row, eth is 1.67× too fast.
#[test]
fn eth_timing_median_walking_speed() {
    let Some(d) = data_dir() else { return };
    let eth = ewap::load_obsmat(&d.join("eth/ewap/seq_eth/obsmat.txt"), ewap::ETH_SECONDS_PER_FRAME).unwrap();
    let hotel = ewap::load_obsmat(&d.join("eth/ewap/seq_hotel/obsmat.txt"), ewap::HOTEL_SECONDS_PER_FRAME).unwrap();
    let (se, sh) = (median_speed(&eth), median_speed(&hotel));
    println!("median speed: eth {se:.3} m/s, hotel {sh:.3} m/s");
    assert!((1.0..=1.6).contains(&se), "eth median speed {se}");
    assert!((1.0..=1.6).contains(&sh), "hotel median speed {sh}");
    // The pitfall, measured: biwi_eth.txt read at 0.4 s per row is far too fast, and right
    // with the physically correct 1/15 s per frame.
    let f = d.join("eth/sgan/all_data/biwi_eth.txt");
    let fast = median_speed(&sgan::load_sgan(&f, sgan::SECONDS_PER_FRAME).unwrap());
    let right = median_speed(&sgan::load_sgan(&f, sgan::seconds_per_frame_for(&f)).unwrap());
    println!("biwi_eth.txt median speed: {fast:.3} m/s at 0.4 s/row, {right:.3} m/s at 0.667 s/row");
    assert!(fast > 2.0 && (1.0..=1.6).contains(&right));
    // The same numbers come out of the training-window builder.
    let (ws, rep) = windows::eth_training_windows(&d, &windows::WindowRule::default()).unwrap();
    assert_eq!(rep.len(), 2);
    assert!((rep[0].median_speed - se).abs() < 1e-9 && (rep[1].median_speed - sh).abs() < 1e-9);
    assert_eq!(ws.len(), rep[0].windows + rep[1].windows);
    assert!(ws.iter().all(|w| (10..=80).contains(&w.vel.len())));
}

/// Rows and tracks of every loader agree with the data README.
#[test]
fn loader_counts_match_the_readme() {
    let Some(d) = data_dir() else { return };
    let c = |t: &[flowmppi_host::data::Track]| {
        let c = LoadCounts::of(t);
        (c.total_rows(), c.total_tracks())
    };
    let ob = |p: &str, spf| c(&ewap::load_obsmat(&d.join(p), spf).unwrap());
    assert_eq!(ob("eth/ewap/seq_eth/obsmat.txt", ewap::ETH_SECONDS_PER_FRAME), (8908, 360));
    assert_eq!(ob("eth/ewap/seq_hotel/obsmat.txt", ewap::HOTEL_SECONDS_PER_FRAME), (6544, 390));
    assert_eq!(ob("ucy/ewap_format/students03/obsmat.txt", 0.04), (21846, 428));
    let sg = |p: &str| c(&sgan::load_sgan(&d.join(p), 0.04).unwrap());
    assert_eq!(sg("eth/sgan/all_data/biwi_eth.txt"), (5492, 360));
    assert_eq!(sg("ucy/sgan/all_data/crowds_zara01.txt"), (5153, 148));
    assert_eq!(sg("ucy/sgan/all_data/students003.txt"), (17953, 434));
    let vs = |p: &str| c(&vsp::load_vsp(&d.join(p), &vsp::UCY_SGAN_H).unwrap());
    assert_eq!(vs("ucy/crowds_raw/zara02/annotation.vsp"), (2375, 204));
    assert_eq!(vs("ucy/crowds_raw/students03/annotation.vsp"), (5779, 434));
    let scales = sdd::read_scales(&d.join("sdd/estimated_scales.yaml")).unwrap();
    assert_eq!(scales.len(), 60);
    assert_eq!(scales[&("hyang".to_string(), "video13".to_string())].certainty, 0.0);
    let s = scales[&("gates".to_string(), "video2".to_string())];
    let (tr, st) =
        sdd::load_annotations_counted(&d.join("sdd/annotations/gates/video2/annotations.txt"), s.metres_per_pixel)
            .unwrap();
    assert_eq!(st.rows, 99_266);
    let lc = LoadCounts::of(&tr);
    assert_eq!(lc.tracks.get(&AgentLabel::Pedestrian), Some(&56));
    assert_eq!(lc.tracks.get(&AgentLabel::Biker), Some(&67));
    assert_eq!(lc.total_rows() + st.lost, st.rows);
}

/// The vsp splines, interpolated linearly and mapped with the students03 scale, land on the
/// sgan zara01 file's positions (within a few cm: sgan interpolated the splines).
#[test]
fn vsp_matches_sgan_zara01() {
    let Some(d) = data_dir() else { return };
    let v = vsp::load_vsp(&d.join("ucy/crowds_raw/zara01/annotation.vsp"), &vsp::UCY_SGAN_H).unwrap();
    let s = sgan::load_sgan(&d.join("ucy/sgan/all_data/crowds_zara01.txt"), 0.04).unwrap();
    let pv = resample::resample_all(&v, resample::DT, vsp::VSP_MAX_GAP);
    let mut errs = Vec::new();
    for t in &s {
        let Some(p) = pv.iter().find(|p| p.id == t.id) else { continue };
        for (time, q) in &t.samples {
            if let Some(r) = p.at((time / resample::DT).round() as i64) {
                errs.push((r[0] - q[0]).hypot(r[1] - q[1]));
            }
        }
    }
    errs.sort_by(f64::total_cmp);
    let med = errs[errs.len() / 2];
    println!(
        "vsp vs sgan zara01: {} positions, median error {med:.4} m, 95% {:.4} m",
        errs.len(),
        errs[errs.len() * 95 / 100]
    );
    assert!(errs.len() > 4000 && med < 0.05, "median {med}");
}

/// Building a suite twice gives the same file, byte for byte; the SDD suite has bicyclists.
#[test]
fn suites_are_deterministic() {
    let Some(d) = data_dir() else { return };
    let a = suite::build_ucy_suite(&d, suite::SUITE_SIZE, &suite::SuiteRule::default()).unwrap();
    let b = suite::build_ucy_suite(&d, suite::SUITE_SIZE, &suite::SuiteRule::default()).unwrap();
    let dir = flowmppi_host::scratch::ScratchDir::new("data-real").unwrap();
    let (pa, pb) = (dir.join("a.suite"), dir.join("b.suite"));
    a.write(&pa).unwrap();
    b.write(&pb).unwrap();
    assert_eq!(std::fs::read(&pa).unwrap(), std::fs::read(&pb).unwrap());
    assert_eq!(a.len(), 300);
    assert_eq!(suite::read_suite(&pa).unwrap(), a);
    println!("ucy: {}", a.counts());
    // With the path-clearance condition every scene is one the recorded pedestrian got through
    // without a collision; the default suite has such scenes.
    assert!(a.counts().recorded_agent_collides > 0);
    let rule = suite::SuiteRule { min_path_clearance: 0.5, ..Default::default() };
    let clear = suite::build_ucy_suite(&d, suite::SUITE_SIZE, &rule).unwrap();
    assert_eq!(clear.len(), 300);
    assert_eq!(clear.counts().recorded_agent_collides, 0);
    assert!(clear.candidates < a.candidates && clear.selection.contains("rejected_path_clearance="));
    let s1 = suite::build_sdd_suite(&d, suite::SUITE_SIZE, &suite::SuiteRule::default()).unwrap();
    let s2 = suite::build_sdd_suite(&d, suite::SUITE_SIZE, &suite::SuiteRule::default()).unwrap();
    assert_eq!(s1.to_text(), s2.to_text());
    let c = s1.counts();
    println!("sdd: {c}");
    assert_eq!(c.scenarios, 300);
    assert!(c.bicyclists > 0 && c.scenarios_with_bicyclists > 0);
    // Every scenario obeys the rule as written in the file.
    for s in a.scenarios.iter().chain(&s1.scenarios) {
        assert!((s.goal[0] - s.start[0]).hypot(s.goal[1] - s.start[1]) >= 2.0);
        assert_eq!(s.robot_path.len(), 81);
        assert!(s.agents.iter().all(|ag| ag.pos.len() == 81 && ag.pos.iter().any(|p| p.is_some())));
    }
    let h = suite::build_suite_from_sgan_file(
        &d.join("eth/sgan/all_data/biwi_hotel.txt"),
        20,
        &suite::SuiteRule::default(),
    )
    .unwrap();
    println!("biwi_hotel.txt: {}", h.counts());
    assert_eq!(h.len(), 20);
    assert!(h.candidates >= 20);
}
