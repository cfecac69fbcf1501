//! Tests of the selection rule and the suite file.

use super::select::{dist_to_polyline, max_speed};
use super::*;
use crate::data::text;

fn walker(id: i64, from: [f64; 2], vel: [f64; 2], t0: f64, t1: f64) -> Track {
    let n = ((t1 - t0) / 0.4).round() as usize;
    let samples = (0..=n)
        .map(|i| {
            let t = t0 + 0.4 * i as f64;
            (t, [from[0] + vel[0] * (t - t0), from[1] + vel[1] * (t - t0)])
        })
        .collect();
    Track { id, label: AgentLabel::Pedestrian, samples }
}

fn crossing_source() -> Source {
    // Robot agent 1 walks along +x; 2, 3 and 4 cross its path; 5 is far away; 6 has a gap.
    let mut tracks = vec![
        walker(1, [0.0, 0.0], [1.0, 0.0], 0.0, 12.0),
        walker(2, [4.0, -5.0], [0.0, 1.0], 0.0, 12.0),
        walker(3, [6.0, 5.0], [0.0, -1.0], 0.0, 12.0),
        walker(4, [2.0, 3.0], [0.0, -0.5], 2.0, 8.0),
        walker(5, [50.0, 50.0], [0.0, 1.0], 0.0, 12.0),
    ];
    let mut gap = walker(6, [3.0, 1.5], [0.1, 0.0], 0.0, 12.0);
    gap.samples.retain(|(t, _)| !(3.0..5.0).contains(t));
    tracks.push(gap);
    Source { name: "synthetic".into(), tracks }
}

#[test]
fn selection_rule_on_synthetic_crossing() {
    let s = build_suite("t", &[crossing_source()], 300, &SuiteRule::default());
    // Robot candidates: every walker with ≥ 2 m displacement whose window fits; agent 1
    // (starts 0, 10, 20, 30, 40 all fit 12 s) gets ≥ 3 near agents only while 2, 3, 4 are
    // ahead of it.
    assert!(!s.is_empty());
    let first = s.scenarios.iter().find(|x| x.robot_id == 1).expect("agent 1 is a robot candidate");
    assert_eq!(first.k0, 0);
    assert_eq!(first.start, [0.0, 0.0]);
    assert_eq!(first.goal, [8.0, 0.0]);
    assert!(first.heading.abs() < 1e-9);
    assert!(first.agents.iter().all(|a| a.id != 6), "agent 6 has a gap in the window: dropped");
    let a4 = first.agents.iter().find(|a| a.id == 4).expect("agent 4 present");
    assert!(a4.pos[19].is_none() && a4.pos[20].is_some() && a4.pos[80].is_some());
    // Written and read back, the suite is identical.
    let p = text::temp_file("suite_rt", "s.suite", b"");
    s.write(&p).unwrap();
    assert_eq!(read_suite(&p).unwrap(), s);
}

#[test]
fn unreachable_goals_and_fast_agents_are_dropped_and_counted() {
    // Agent 1 as before; 8 runs at 2.4 m/s (walking pace, but 19.2 m in 8 s: out of reach
    // at 2 m/s); 9 rides at 3 m/s for one second in the middle of a slow walk.
    let mut src = crossing_source();
    src.tracks.push(walker(8, [0.0, -1.5], [2.4, 0.0], 0.0, 12.0));
    let mut bike = walker(9, [0.0, 1.5], [0.5, 0.0], 0.0, 12.0);
    for (t, p) in &mut bike.samples {
        p[0] = 0.5 * *t + 2.5 * (*t - 4.0).clamp(0.0, 1.2);
    }
    src.tracks.push(bike);
    let s = build_suite("t", std::slice::from_ref(&src), 300, &SuiteRule::default());
    assert!(s.scenarios.iter().all(|x| x.robot_id != 8 && x.robot_id != 9), "both dropped");
    assert!(s.scenarios.iter().any(|x| x.robot_id == 1));
    let count = |key: &str| -> usize {
        let v = s.selection.split_whitespace().find_map(|w| w.strip_prefix(key)).unwrap_or_else(|| panic!("{key}"));
        v.parse().unwrap()
    };
    assert!(count("rejected_goal_distance=") >= 1, "{}", s.selection);
    assert!(count("rejected_agent_speed=") >= 1, "{}", s.selection);
    assert!(s.rule.contains("max_goal_distance=16m") && s.rule.contains("max_agent_speed=2.5m/s"), "{}", s.rule);
    // Off, both come back, and the rule text is the one of the older suites.
    let off = SuiteRule { max_goal_distance: 0.0, max_agent_speed: 0.0, ..SuiteRule::default() };
    let old = build_suite("t", &[src], 300, &off);
    assert!(old.scenarios.iter().any(|x| x.robot_id == 8) && old.scenarios.iter().any(|x| x.robot_id == 9));
    assert!(!old.rule.contains("max_goal") && !old.selection.contains("rejected_goal"), "{}", old.rule);
    assert!((max_speed(&[[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]], 2) - 1.0).abs() < 1e-12);
}

#[test]
fn start_clearance_and_picking() {
    let mut src = crossing_source();
    // A companion 0.6 m beside agent 1 the whole time: every scenario of agent 1 is out.
    src.tracks.push(walker(7, [0.0, 0.6], [1.0, 0.0], 0.0, 12.0));
    let s = build_suite("t", &[src], 300, &SuiteRule::default());
    assert!(s.scenarios.iter().all(|x| x.robot_id != 1 && x.robot_id != 7));
    // Even spacing picks ⌊i·C/n⌋.
    let all = build_suite("t", &[crossing_source()], 1000, &SuiteRule::default());
    let two = build_suite("t", &[crossing_source()], 2, &SuiteRule::default());
    assert_eq!(two.len(), 2.min(all.len()));
    assert_eq!(two.scenarios[0], all.scenarios[0]);
    if all.len() >= 2 {
        assert_eq!(two.scenarios[1], all.scenarios[all.len() / 2]);
    }
    // An offset of one half picks the candidates halfway between.
    let half = SuiteRule { pick_offset: 0.5, ..SuiteRule::default() };
    let shifted = build_suite("t", &[crossing_source()], 2, &half);
    assert!(all.len() >= 4, "{} candidates", all.len());
    assert_eq!(shifted.scenarios[0], all.scenarios[all.len() / 4]);
    assert_eq!(shifted.scenarios[1], all.scenarios[3 * all.len() / 4]);
    assert!(shifted.rule.contains("pick_offset=0.5") && !two.rule.contains("pick_offset"));
}

#[test]
fn path_clearance_rule() {
    // A companion 0.4 m beside agent 1 from t = 2 s on (not at the start, so the start
    // clearance keeps agent 1's scenarios): the recorded agent itself would collide.
    let mut src = crossing_source();
    src.tracks.push(walker(7, [2.0, 0.4], [1.0, 0.0], 2.0, 12.0));
    let off = build_suite("t", std::slice::from_ref(&src), 300, &SuiteRule::default());
    let with_1: Vec<&Scenario> = off.scenarios.iter().filter(|x| x.robot_id == 1).collect();
    assert!(!with_1.is_empty(), "off by default: agent 1's scenarios stay");
    let (d, k) = with_1[0].path_clearance().unwrap();
    assert!((d - 0.4).abs() < 1e-3 && k == 20, "closest approach {d} m at step {k}");
    assert!(off.counts().recorded_agent_collides >= with_1.len());
    assert!(!off.rule.contains("path_clearance") && !off.selection.contains("path_clearance"));
    let rule = SuiteRule { min_path_clearance: 0.5, ..SuiteRule::default() };
    let on = build_suite("t", &[src], 300, &rule);
    assert!(on.scenarios.iter().all(|x| x.robot_id != 1 && x.robot_id != 7), "agent 1 and 7 are out");
    assert!(on.scenarios.iter().all(|x| x.path_clearance().is_none_or(|(d, _)| d >= 0.5)));
    assert_eq!(on.counts().recorded_agent_collides, 0);
    assert!(on.rule.contains("min_path_clearance=0.5m"), "{}", on.rule);
    assert!(on.selection.contains("rejected_path_clearance="), "{}", on.selection);
    assert!(!on.is_empty(), "the other walkers still make scenarios");
}

#[test]
fn entry_clearance_rule() {
    // Agent 7 enters the view at t = 3 s, 0.6 m beside agent 1's path (y = 0), and walks
    // away from it (never within 1.6 m of agent 1 itself): in agent 1's windows from 0, 1
    // and 2 s it enters mid-episode; from 3 s on it is there at the start.
    let mut src = crossing_source();
    src.tracks.push(walker(7, [5.0, 0.6], [0.0, 0.5], 3.0, 12.0));
    let agent_1 = |s: &Suite| s.scenarios.iter().filter(|x| x.robot_id == 1).map(|x| x.k0).collect::<Vec<_>>();
    let off = build_suite("t", std::slice::from_ref(&src), 300, &SuiteRule::default());
    assert!(agent_1(&off).contains(&0), "off by default: {:?}", agent_1(&off));
    assert!(!off.rule.contains("entry_clearance") && !off.selection.contains("entry_clearance"));
    let rule = SuiteRule { min_entry_clearance: 1.0, ..SuiteRule::default() };
    let on = build_suite("t", std::slice::from_ref(&src), 300, &rule);
    assert!(agent_1(&on).iter().all(|&k0| k0 >= 30), "{:?}", agent_1(&on));
    assert!(agent_1(&on).contains(&30), "present at the start is not an entry: {:?}", agent_1(&on));
    let dropped = agent_1(&off).len() - agent_1(&on).len();
    assert!(dropped >= 3, "the windows from 0, 10 and 20 go: {:?} -> {:?}", agent_1(&off), agent_1(&on));
    assert!(on.rule.contains("min_entry_clearance=1m"), "{}", on.rule);
    assert!(on.selection.contains("rejected_entry_clearance="), "{}", on.selection);
    // At 0.5 m the entry (0.6 m from the path) is far enough.
    let near = build_suite("t", &[src], 300, &SuiteRule { min_entry_clearance: 0.5, ..SuiteRule::default() });
    assert_eq!(agent_1(&near), agent_1(&off));
}

#[test]
fn malformed_suite_file() {
    let s = build_suite("t", &[crossing_source()], 3, &SuiteRule::default());
    let txt = s.to_text();
    let bad = txt.replacen("agent 2 Pedestrian", "agent 2 Unicorn", 1);
    let p = text::temp_file("suite_bad", "s.suite", bad.as_bytes());
    let e = format!("{:#}", read_suite(&p).unwrap_err());
    assert!(e.contains("s.suite:") && e.contains("Unicorn"), "{e}");
    let p = text::temp_file("suite_trunc", "s.suite", &txt.as_bytes()[..txt.len() / 2]);
    assert!(read_suite(&p).is_err());
}

#[test]
fn polyline_distance() {
    let path = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]];
    assert!((dist_to_polyline([2.0, 1.5], &path) - 1.5).abs() < 1e-12);
    assert!((dist_to_polyline([5.0, 2.0], &path) - 1.0).abs() < 1e-12);
    assert!((dist_to_polyline([-3.0, 4.0], &path) - 5.0).abs() < 1e-12);
}
