//! Deterministic fuzzing of everything that takes outside input: `plan()` of every planner,
//! every dataset loader, the model blob parser and the firmware's scenario decoder.
//!
//! Each target draws its cases from its own seeded generator, so a run is the same every
//! time and a failure names the case that broke it (rerun with `FLOWMPPI_FUZZ_FROM=<case>`).
//! The test command runs the default number of cases per target (10⁵, fewer for the
//! planners whose full plans cost milliseconds; the table is [`default_cases`]). Longer runs:
//!
//! ```sh
//! FLOWMPPI_FUZZ_CASES=1000000 cargo test --release -p flowmppi-tests --test fuzz -- --nocapture
//! ```
//!
//! Each target prints its case count, time and the error classes it met.
//!
//! Invariants checked:
//! - no panic anywhere; a plan's control and sequence are finite and the control is within
//!   the robot's limits;
//! - after any error the same planner plans a valid observation correctly;
//! - a loader's error names the file, and names the line when one line was damaged;
//! - every single-byte change or truncation of a shipped blob is rejected; a resealed
//!   (checksum-fixed) corruption either is rejected or loads and evaluates without panicking.

#![allow(clippy::unwrap_used)]

#[allow(dead_code)]
#[path = "../../firmware/src/cfm_config.rs"]
mod cfm_config;
#[allow(dead_code)]
#[path = "../../firmware/src/config.rs"]
mod config;
#[allow(dead_code)]
#[path = "../../firmware/src/scenario.rs"]
mod scenario;

use flowmppi_core::prior::{Field, VelocityField, blob};
use flowmppi_core::rng::Xoshiro128pp;
use flowmppi_core::{Error, Human, Observation, Planner, RobotKind, RobotModel, RobotState, Vec2};
use flowmppi_host::data::{ewap, sdd, sgan, suite, trajnet, vsp, windows};
use flowmppi_host::scratch::ScratchDir;
use flowmppi_tests::on_big_stack;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// Cases per target in the test command (`FLOWMPPI_FUZZ_CASES` overrides every one).
fn default_cases(target: &str) -> usize {
    match target {
        // Full plans of the paper configuration take milliseconds each.
        "plan-cfm-paper" => 1_000,
        "plan-cfm-mcu" | "plan-mppi-paper" => 5_000,
        "plan-host-default" => 10_000,
        // Two paper-sized CFM-MPPI* planners.
        "plan-host-all-candidates" => 1_000,
        "plan-mppi-mcu" => 100_000,
        "plan-goal-hold" => 100_000,
        _ => 100_000,
    }
}

fn cases(target: &str) -> std::ops::Range<usize> {
    let n = std::env::var("FLOWMPPI_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default_cases(target));
    let from = std::env::var("FLOWMPPI_FUZZ_FROM").ok().and_then(|v| v.parse().ok()).unwrap_or(0);
    from..from + n
}

/// What a target met, printed at the end.
#[derive(Default)]
struct Tally {
    ok: usize,
    errors: BTreeMap<String, usize>,
}

impl Tally {
    fn err(&mut self, class: impl Into<String>) {
        *self.errors.entry(class.into()).or_default() += 1;
    }
    fn report(&self, target: &str, n: usize, t0: Instant) {
        println!(
            "fuzz {target}: {n} cases in {:.1} s, {} accepted, errors {:?}",
            t0.elapsed().as_secs_f64(),
            self.ok,
            self.errors
        );
    }
}

/// Random values, weighted towards the ones that break code.
struct Gen(Xoshiro128pp);

impl Gen {
    fn new(target: &str, case: usize) -> Self {
        let h = target.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3));
        Gen(Xoshiro128pp::from_u64(h ^ (case as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)))
    }
    fn below(&mut self, n: usize) -> usize {
        (self.0.next_word() as usize) % n.max(1)
    }
    fn chance(&mut self, one_in: usize) -> bool {
        self.below(one_in) == 0
    }
    fn uniform(&mut self, lo: f32, hi: f32) -> f32 {
        self.0.uniform(lo, hi)
    }
    /// A float: NaN, ±∞, ±1e30, a subnormal, random bits, ±0 or an ordinary value.
    fn weird(&mut self) -> f32 {
        match self.below(9) {
            0 => f32::NAN,
            1 => f32::INFINITY,
            2 => f32::NEG_INFINITY,
            3 => 1e30 * if self.chance(2) { 1.0 } else { -1.0 },
            4 => f32::from_bits(self.0.next_word() & 0x807f_ffff),
            5 => f32::from_bits(self.0.next_word()),
            6 => -0.0,
            _ => self.uniform(-50.0, 50.0),
        }
    }
    /// An ordinary value in `[lo, hi)`, or (one in `one_in`) a weird one.
    fn value(&mut self, lo: f32, hi: f32, one_in: usize) -> f32 {
        if self.chance(one_in) { self.weird() } else { self.uniform(lo, hi) }
    }
}

// ---- plan() ---------------------------------------------------------------------------------

/// One fuzzed observation: half are clean (every field ordinary, humans anywhere from on top
/// of the robot to far away, up to 44 of them), half have weird fields.
fn observation(g: &mut Gen, humans: &mut Vec<Human>) -> (RobotState, Vec2) {
    let one_in = if g.chance(2) { usize::MAX } else { 4 };
    let robot = RobotState {
        pos: Vec2::new(g.value(-20.0, 20.0, one_in), g.value(-20.0, 20.0, one_in)),
        heading: g.value(-7.0, 7.0, one_in),
        vel: Vec2::new(g.value(-3.0, 3.0, one_in), g.value(-3.0, 3.0, one_in)),
    };
    let goal = Vec2::new(g.value(-20.0, 20.0, one_in), g.value(-20.0, 20.0, one_in));
    humans.clear();
    let n = match g.below(4) {
        0 => 0,
        1 => g.below(4),
        2 => g.below(17),
        _ => g.below(45),
    };
    for _ in 0..n {
        let pos = if g.chance(8) {
            robot.pos // on top of the robot
        } else {
            robot.pos + Vec2::new(g.value(-6.0, 6.0, one_in), g.value(-6.0, 6.0, one_in))
        };
        humans.push(Human::new(pos, Vec2::new(g.value(-2.5, 2.5, one_in), g.value(-2.5, 2.5, one_in))));
    }
    (robot, goal)
}

fn check_plan(
    p: &mut dyn Planner,
    robot: &flowmppi_core::Robot,
    obs: &Observation<'_>,
    what: &str,
) -> Result<(), Error> {
    match p.plan(obs) {
        Ok(plan) => {
            assert!(plan.control.iter().all(|c| c.is_finite()), "{what}: non-finite control {:?}", plan.control);
            assert!(robot.limits().contains(plan.control), "{what}: control {:?} outside the limits", plan.control);
            assert!(!plan.sequence.is_empty(), "{what}: empty sequence");
            assert!(plan.sequence.iter().all(|u| u.iter().all(|c| c.is_finite())), "{what}: non-finite sequence");
            Ok(())
        }
        Err(e) => Err(e),
    }
}

/// Fuzzes `planner` (seeded planners: sequences of observations, random resets); after every
/// error it must plan a valid observation.
fn fuzz_planner(target: &str, planner: &mut dyn Planner, kind: RobotKind, range: std::ops::Range<usize>) {
    let robot = kind.model();
    let t0 = Instant::now();
    let mut tally = Tally::default();
    let mut humans = Vec::new();
    let valid = [Human::new(Vec2::new(2.0, 1.0), Vec2::new(-0.5, 0.0))];
    let n = range.len();
    for case in range {
        let mut g = Gen::new(target, case);
        if g.chance(40) {
            planner.reset(u64::from(g.0.next_word()));
        }
        let (state, goal) = observation(&mut g, &mut humans);
        let obs = Observation { robot: state, goal, humans: &humans };
        let what = format!("{target} case {case}");
        match check_plan(planner, &robot, &obs, &what) {
            Ok(()) => tally.ok += 1,
            Err(e) => {
                tally.err(format!("{e:?}"));
                let ok = Observation { robot: RobotState::AT_REST_ORIGIN, goal: Vec2::new(5.0, 0.0), humans: &valid };
                let after = check_plan(planner, &robot, &ok, &format!("{what} (recovery)"));
                assert!(after.is_ok(), "{what}: after {e:?} a valid observation gives {after:?}");
            }
        }
    }
    tally.report(target, n, t0);
}

#[test]
fn fuzz_plan_mppi_mcu_and_paper() {
    let mut mcu = config::mppi_mcu();
    fuzz_planner("plan-mppi-mcu", &mut mcu, config::ROBOT, cases("plan-mppi-mcu"));
    let mut paper = config::mppi_paper();
    fuzz_planner("plan-mppi-paper", &mut paper, config::ROBOT, cases("plan-mppi-paper"));
}

/// "mppi-mcu" behind the goal hold, with a radius (30 m) at which the hold's check runs on
/// most observations, fuzzed or not (goals and robots lie within 40 m of each other): a plan
/// within the limits or the planner's error, never a panic.
#[test]
fn fuzz_plan_goal_hold() {
    use flowmppi_core::goal_hold::{GoalHold, GoalHoldConfig};
    let robot = config::ROBOT.model();
    let cfg = GoalHoldConfig { radius_m: 30.0, ..GoalHoldConfig::default() };
    let mut held = GoalHold::<_, { flowmppi_core::HORIZON }>::new(config::mppi_mcu(), robot, cfg).unwrap();
    fuzz_planner("plan-goal-hold", &mut held, config::ROBOT, cases("plan-goal-hold"));
    assert!(held.held_steps() > 0, "the hold acted on some observations");
}

#[test]
fn fuzz_plan_cfm_mcu() {
    on_big_stack(|| {
        let mut slot = Box::new(core::mem::MaybeUninit::uninit());
        let p = cfm_config::cfm_mcu(&mut slot, flowmppi_models::MLP_H128_INT8).unwrap();
        fuzz_planner("plan-cfm-mcu", p, config::ROBOT, cases("plan-cfm-mcu"));
    });
}

#[test]
fn fuzz_plan_cfm_paper() {
    on_big_stack(|| {
        let mut slot = Box::new(core::mem::MaybeUninit::uninit());
        let p = cfm_config::cfm_paper(&mut slot, flowmppi_models::MLP_H128_INT8).unwrap();
        fuzz_planner("plan-cfm-paper", p, config::ROBOT, cases("plan-cfm-paper"));
    });
}

/// The host's planners as `flowmppi eval` builds them (the built-in default configuration,
/// the shipped model), every planner on both robots, a share of the cases each.
#[test]
fn fuzz_plan_host_default() {
    on_big_stack(|| {
        let cfg = flowmppi_host::planner_config::PlannerConfig::builtin();
        let all = cases("plan-host-default");
        for name in flowmppi_host::planners::NAMES {
            for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
                // Each planner with its shipped model (the flow or the diffusion one).
                let mut p = flowmppi_host::planners::build_with(name, kind.model(), 1, None, &cfg).unwrap();
                let target = format!("plan-host-default/{name}/{}", kind.name());
                // The paper-sized CFM planners cost milliseconds a plan, the diffusion ones
                // (50 DDIM steps) tens: smaller shares.
                let share = if flowmppi_host::planners::is_diffusion(name) {
                    all.len() / 400
                } else if name.starts_with("cfm") {
                    all.len() / 40
                } else {
                    all.len() / 4
                };
                fuzz_planner(&target, p.as_mut(), kind, all.start..all.start + share.max(1));
            }
        }
    });
}

/// CFM-MPPI* of the built-in default with every candidate that is not a guided sample kept
/// (the last plan, a braking plan, a goal plan at 2 m/s), on both robots: what those
/// candidates compute from a hostile observation (a goal on the robot, a human on it, huge
/// but finite coordinates) is an error or a finite plan, never a panic.
#[test]
fn fuzz_plan_host_all_candidates() {
    on_big_stack(|| {
        let cfg = flowmppi_host::planner_config::PlannerConfig::builtin();
        let cfg = ["refine.keep_previous_plan=true", "refine.keep_braking_plan=true", "refine.goal_plan_speed=2"]
            .iter()
            .fold(cfg, |c, set| c.with_set(set).unwrap());
        let all = cases("plan-host-all-candidates");
        for kind in [RobotKind::Unicycle, RobotKind::DoubleIntegrator] {
            let mut p = flowmppi_host::planners::build_with("cfm-mppi-star", kind.model(), 1, None, &cfg).unwrap();
            let target = format!("plan-host-all-candidates/{}", kind.name());
            fuzz_planner(&target, p.as_mut(), kind, all.clone());
        }
    });
}

// ---- loaders ---------------------------------------------------------------------------------

/// A valid file of each text format, made here (no data needed).
fn seed_text(format: &str) -> String {
    let mut s = String::new();
    use std::fmt::Write;
    match format {
        "sgan" => {
            for f in 0..12 {
                for id in 1..4 {
                    let _ = writeln!(
                        s,
                        "{}\t{id}\t{:.3}\t{:.3}",
                        f * 10,
                        1.0 + 0.4 * f as f64 + id as f64,
                        2.0 * id as f64
                    );
                }
            }
        }
        "obsmat" => {
            for f in 0..12 {
                for id in 1..4 {
                    let _ = writeln!(s, "{} {id} {:.3} 0 {:.3} 0.1 0 0.2", f * 6, 0.5 * f as f64, id as f64);
                }
            }
        }
        "trajnet" => {
            for f in 0..20 {
                for id in 1..3 {
                    let _ = writeln!(s, "{} {id} {:.3} {:.3}", f * 12, 0.4 * f as f64, id as f64);
                }
            }
        }
        "sdd" => {
            for f in 0..15 {
                for id in 0..3 {
                    let x = 100 + 5 * f + 30 * id;
                    let label = ["Pedestrian", "Biker", "Cart"][id % 3];
                    let _ = writeln!(s, "{id} {x} 50 {} 70 {} {} 0 0 \"{label}\"", x + 20, f * 12, u8::from(f == 7));
                }
            }
        }
        "scales" => {
            s.push_str("gates:\n  video0:\n    certainty: 1.0\n    scale: 0.04\n  video1:\n    certainty: 0.0\n    scale: 0.05\n");
            s.push_str("hyang:\n  video3:\n    scale: 0.03 # comment\n");
        }
        "vsp" => {
            s.push_str("2 - the number of splines\n3 - Num of control points\n");
            s.push_str("279.0 -123.0 0 87.4 - (2D point, m_id)\n250.0 -120.0 25 88.0 - (2D point, m_id)\n");
            s.push_str("218.0 -118.0 50 90.0 - (2D point, m_id)\n2 - Num of control points\n0 0 50 0\n10 5 75 0\n");
            s.push_str("1 - number of line obstacles\n-379.0 -300.0 380.0 -300.0 1 - left(x,y) right(x,y), type\n");
        }
        "homography" => s.push_str("0.021 0 7.57\n0 0.0238 6.87\n0 0 1\n"),
        "suite" => {
            let dir = ScratchDir::new("fuzz-suite").unwrap();
            let f = dir.join("crowd.txt");
            // Ten walkers in two opposing streams that cross.
            let mut t = String::new();
            for fr in 0..200 {
                for id in 0..10 {
                    let d = if id % 2 == 0 { 1.0 } else { -1.0 };
                    let x = if d > 0.0 { 0.0 } else { 60.0 } + d * 0.48 * fr as f64 + (id % 5) as f64 * 3.0;
                    let y = (id % 5) as f64 + 0.3 * (id / 5) as f64;
                    let _ = writeln!(t, "{}\t{id}\t{x:.3}\t{y:.3}", fr * 10);
                }
            }
            std::fs::write(&f, t).unwrap();
            // Three scenarios: every kind of line is there, and a case parses in a
            // quarter of the time twelve took (this target was the fuzz run's longest).
            let built = suite::build_suite_from_sgan_file(&f, 3, &suite::SuiteRule::default())
                .unwrap_or_else(|e| panic!("seed suite: {e:#}"));
            s = built.to_text();
        }
        _ => unreachable!("{format}"),
    }
    s
}

/// Damages `text`: one line changed (returns its 1-based number), or whole-file damage.
fn damage(g: &mut Gen, text: &str) -> (String, Option<usize>) {
    let mut lines: Vec<String> = text.split('\n').map(str::to_owned).collect();
    let tokens = [
        "nan",
        "inf",
        "-inf",
        "1e400",
        "-",
        "",
        "x",
        "99999999999999999999",
        "0.5.5",
        "\"",
        "-1",
        "1e-320",
        "\u{fffd}",
    ];
    match g.below(6) {
        0 | 1 => {
            // Replace one token of one non-blank line.
            let candidates: Vec<usize> = (0..lines.len()).filter(|&i| !lines[i].trim().is_empty()).collect();
            let i = candidates[g.below(candidates.len())];
            let mut parts: Vec<String> = lines[i].split_whitespace().map(str::to_owned).collect();
            let k = g.below(parts.len());
            parts[k] = tokens[g.below(tokens.len())].to_owned();
            if g.chance(4) {
                parts.truncate(g.below(parts.len() + 1));
            }
            lines[i] = parts.join(" ");
            (lines.join("\n"), Some(i + 1))
        }
        2 => {
            // Delete or duplicate lines.
            for _ in 0..=g.below(3) {
                let i = g.below(lines.len());
                if g.chance(2) {
                    lines.remove(i);
                } else {
                    let l = lines[i].clone();
                    lines.insert(i, l);
                }
                if lines.is_empty() {
                    break;
                }
            }
            (lines.join("\n"), None)
        }
        3 => {
            let n = g.below(text.len() + 1);
            (text.chars().take(n).collect(), None)
        }
        4 => {
            // Random bytes flipped (kept as text).
            let mut b = text.as_bytes().to_vec();
            for _ in 0..=g.below(4) {
                let i = g.below(b.len());
                b[i] = b" \t\n\r0123456789.-e+xn\"#:"[g.below(23)];
            }
            (String::from_utf8_lossy(&b).into_owned(), None)
        }
        _ => ("\r\n".repeat(g.below(3)) + text.replace('\n', if g.chance(2) { "\r\n" } else { "\n\n" }).as_str(), None),
    }
}

fn fuzz_loader(format: &str, name: &str, parse: &dyn Fn(&Path, &str) -> anyhow::Result<()>) {
    let target = format!("load-{format}");
    let seed = seed_text(format);
    let path = Path::new("/fuzz").join(name);
    parse(&path, &seed).unwrap_or_else(|e| panic!("{target}: the seed file must load: {e:#}"));
    let t0 = Instant::now();
    let mut tally = Tally::default();
    let range = cases(&target);
    let n = range.len();
    for case in range {
        let mut g = Gen::new(&target, case);
        let (text, line) = damage(&mut g, &seed);
        match parse(&path, &text) {
            Ok(()) => tally.ok += 1,
            Err(e) => {
                let msg = format!("{e:#}");
                assert!(msg.contains(name), "{target} case {case}: the error does not name the file: {msg}");
                let names_a_line = msg.contains(&format!("{name}:"));
                if let Some(l) = line {
                    // A damaged line is reported with a line number (that line, or a later one
                    // that the damage made inconsistent, e.g. a repeated time).
                    assert!(
                        names_a_line || msg.contains("ends"),
                        "{target} case {case}: line {l} damaged, error: {msg}"
                    );
                }
                tally.err(if names_a_line { "line" } else { "file" });
            }
        }
    }
    tally.report(&target, n, t0);
}

#[test]
fn fuzz_loaders() {
    fuzz_loader("sgan", "crowds.txt", &|p, s| sgan::parse_sgan(p, s, sgan::SECONDS_PER_FRAME).map(drop));
    fuzz_loader("obsmat", "obsmat.txt", &|p, s| ewap::parse_obsmat(p, s, ewap::ETH_SECONDS_PER_FRAME).map(drop));
    fuzz_loader("trajnet", "gates_2.txt", &|p, s| trajnet::parse_trajnet(p, s).map(drop));
    fuzz_loader("sdd", "annotations.txt", &|p, s| sdd::parse_annotations(p, s, 0.04).map(drop));
    fuzz_loader("scales", "estimated_scales.yaml", &|p, s| sdd::parse_scales(p, s).map(drop));
    fuzz_loader("vsp", "annotation.vsp", &|p, s| vsp::parse_vsp(p, s, &vsp::UCY_SGAN_H).map(drop));
    fuzz_loader("homography", "H.txt", &|p, s| vsp::parse_homography(p, s).map(drop));
    fuzz_loader("suite", "ucy.suite", &|p, s| suite::parse_suite(p, s).map(drop));
}

// ---- binary formats --------------------------------------------------------------------------

/// Damages `bytes`: flips, truncation, insertion or a resealed edit (checksum fixed).
fn damage_bytes(g: &mut Gen, bytes: &[u8]) -> (Vec<u8>, &'static str) {
    let mut b = bytes.to_vec();
    match g.below(5) {
        0 => {
            let i = g.below(b.len());
            b[i] ^= (g.below(255) + 1) as u8;
            (b, "flip")
        }
        1 => {
            b.truncate(g.below(b.len()));
            (b, "truncation")
        }
        2 => {
            let i = g.below(b.len() + 1);
            b.insert(i, g.0.next_word() as u8);
            (b, "insertion")
        }
        _ => {
            for _ in 0..=g.below(3) {
                // Mostly the header and the first records, where the structure is.
                let i = if g.chance(2) { g.below(b.len().min(256)) } else { g.below(b.len()) };
                b[i] = g.0.next_word() as u8;
            }
            (b, "resealed")
        }
    }
}

#[test]
fn fuzz_blob_parser() {
    let target = "blob";
    let t0 = Instant::now();
    let mut tally = Tally::default();
    let shipped: Vec<&[u8]> = flowmppi_models::ALL.iter().flat_map(|(_, a, b)| [*a, *b]).collect();
    let range = cases(target);
    let n = range.len();
    let mut out = vec![Vec2::zeros(); 2 * 80];
    let mut scratch = vec![0.0f32; 1 << 16];
    for case in range {
        let mut g = Gen::new(target, case);
        let src = shipped[g.below(shipped.len())];
        let (mut b, kind) = damage_bytes(&mut g, src);
        if kind == "resealed" && b.len() >= 4 {
            let end = b.len() - 4;
            let h = blob::fnv1a32(&b[..end]);
            b[end..].copy_from_slice(&h.to_le_bytes());
        }
        match Field::from_blob(&b) {
            Err(e) => tally.err(format!("{e:?}")),
            Ok(f) => {
                assert_eq!(kind, "resealed", "case {case}: a {kind} of a shipped blob was accepted");
                // Weights are data: evaluation must not panic, whatever it returns.
                let len = f.max_len().min(20);
                let z = vec![Vec2::new(0.1, -0.1); 2 * len];
                if f.scratch_len(len) <= scratch.len() {
                    let _ = f.eval_batch(&z, len, Vec2::new(0.4, 0.1), 0.5, &mut out[..2 * len], &mut scratch);
                }
                tally.ok += 1;
            }
        }
    }
    tally.report(target, n, t0);
}

#[test]
fn fuzz_training_windows_and_scenario_files() {
    // Training windows.
    let ws: Vec<windows::TrainingWindow> = (0..20)
        .map(|i| windows::TrainingWindow {
            vel: (0..(5 + i * 3).min(80)).map(|k| [0.1 * k as f32, -0.05 * i as f32]).collect(),
        })
        .collect();
    let dir = ScratchDir::new("fuzz-windows").unwrap();
    let wpath = dir.join("w.bin");
    windows::write_windows(&wpath, &ws).unwrap();
    let wbytes = std::fs::read(&wpath).unwrap();
    assert_eq!(windows::parse_windows(&wbytes).unwrap().len(), 20);
    // A scenario file of the firmware's format.
    let sbytes = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../firmware/scenario.bin")).unwrap();
    for (target, bytes) in [("windows", &wbytes), ("scenario", &sbytes)] {
        let t0 = Instant::now();
        let mut tally = Tally::default();
        let range = cases(target);
        let n = range.len();
        let mut humans = vec![Human::default(); 64];
        for case in range {
            let mut g = Gen::new(target, case);
            let (b, _) = damage_bytes(&mut g, bytes);
            let ok = if target == "windows" {
                windows::parse_windows(&b).map(drop).map_err(|e| format!("{e:#}"))
            } else {
                scenario::Scenario::parse(&b).map_err(|e| format!("{e:?}")).and_then(|sc| {
                    let mut it = sc.steps();
                    while let Some(obs) = it.next_into(&mut humans).map_err(|e| format!("{e:?}"))? {
                        let _ = obs.robot;
                    }
                    Ok(())
                })
            };
            match ok {
                Ok(()) => tally.ok += 1,
                // The class: the message without its numbers.
                Err(e) => tally.err(e.split(|c: char| c.is_ascii_digit() || c == '(').next().unwrap_or("").trim()),
            }
        }
        tally.report(target, n, t0);
    }
}
