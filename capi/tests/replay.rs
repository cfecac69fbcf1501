//! The C API plans the firmware's recorded scenario with the firmware's configurations and
//! gives the firmware's (and so the Rust host's) controls bit for bit, and it refuses bad input
//! with the right error instead of crashing.
//!
//! The lines are written by the firmware's own formatter (`firmware/src/config.rs`, included
//! by path) and compared with `firmware/expected/<config>.txt`, which
//! `tests/tests/firmware_replay.rs` checks against the host planners.

use flowmppi::*;
use flowmppi_core::{Human, Plan, Vec2};
use std::ffi::CStr;
use std::path::{Path, PathBuf};
use std::ptr;

#[allow(dead_code)]
#[path = "../../firmware/src/config.rs"]
mod config;
#[allow(dead_code)]
#[path = "../../firmware/src/scenario.rs"]
mod scenario;

fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../firmware")
}

/// Storage aligned for any planner, on the heap (the paper CFM planner is ~0.7 MB).
struct Storage {
    words: Vec<u128>,
}

impl Storage {
    fn new(bytes: usize) -> Self {
        Self { words: vec![0u128; bytes.div_ceil(16)] }
    }
    fn ptr(&mut self) -> *mut std::ffi::c_void {
        self.words.as_mut_ptr().cast()
    }
    fn len(&self) -> usize {
        self.words.len() * 16
    }
}

fn init(cfg: &FmConfig, storage: &mut Storage) -> *mut FmPlanner {
    let mut p: *mut FmPlanner = ptr::null_mut();
    // SAFETY: storage is valid for its length and outlives the planner; NULL model = shipped.
    let e = unsafe { fm_planner_init(storage.ptr(), storage.len(), cfg, ptr::null(), 0, &mut p) };
    assert_eq!(e, FmError::Ok);
    assert!(!p.is_null());
    p
}

fn fm(v: Vec2) -> FmVec2 {
    FmVec2 { x: v.x, y: v.y }
}

/// The lines of the first `steps` recorded steps, planned through the C API.
fn capi_lines(cfg: FmConfig, steps: usize) -> Vec<String> {
    // SAFETY: `cfg` is a valid config.
    let size = unsafe { fm_planner_size(&cfg) };
    assert!(size > 0);
    let mut storage = Storage::new(size);
    let p = init(&cfg, &mut storage);
    let bytes = std::fs::read(firmware_dir().join("scenario.bin")).unwrap();
    let sc = scenario::Scenario::parse(&bytes).unwrap();
    let mut it = sc.steps();
    let mut humans = vec![Human::default(); 64];
    let mut out = Vec::new();
    for k in 0..steps {
        let obs = it.next_into(&mut humans).unwrap().unwrap();
        let fm_humans: Vec<FmHuman> = obs.humans.iter().map(|h| FmHuman { pos: fm(h.pos), vel: fm(h.vel) }).collect();
        let r = obs.robot;
        let o = FmObservation {
            robot: FmRobotState { pos: fm(r.pos), heading: r.heading, vel: fm(r.vel) },
            goal: fm(obs.goal),
            humans: fm_humans.as_ptr(),
            human_count: fm_humans.len(),
        };
        let mut plan = FmPlan::default();
        let mut seq = [FmVec2::default(); FM_HORIZON];
        // SAFETY: valid handle, observation, plan and sequence buffer.
        let e = unsafe { fm_planner_plan(p, &o, &mut plan, seq.as_mut_ptr(), seq.len()) };
        assert_eq!(e, FmError::Ok, "step {k}");
        let sequence: Vec<Vec2> = seq[..plan.sequence_len].iter().map(|u| Vec2::new(u.x, u.y)).collect();
        let plan = Plan { control: Vec2::new(plan.control.x, plan.control.y), sequence: &sequence, cost: plan.cost };
        let mut line = String::new();
        config::write_step(&mut line, k, &plan).unwrap();
        out.push(line);
    }
    // SAFETY: valid handle.
    assert_eq!(unsafe { fm_planner_deinit(p) }, FmError::Ok);
    out
}

fn expected(config: &str) -> Vec<String> {
    let path = firmware_dir().join("expected").join(format!("{config}.txt"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    text.lines()
        .filter(|l| l.starts_with("step="))
        .map(|l| l.split(" instr=").next().unwrap_or(l).to_string())
        .collect()
}

fn config(planner: FmPlannerKind, size: FmSize) -> FmConfig {
    FmConfig {
        planner: planner as u32,
        size: size as u32,
        dynamics: FmDynamics::Unicycle as u32,
        mppi_samples: 0,
        seed: config::SEED,
        ..FmConfig::default()
    }
}

fn check(name: &str, cfg: FmConfig, steps: usize) {
    let want = expected(name);
    assert_eq!(want.len(), steps, "{name}: expected file has {} step lines", want.len());
    assert_eq!(capi_lines(cfg, steps), want, "{name}: the C API differs from the firmware and the host");
}

#[test]
fn mppi_mcu_matches_the_firmware_bit_for_bit() {
    check("mppi-mcu", config(FmPlannerKind::Mppi, FmSize::Mcu), config::MCU_STEPS);
}

#[test]
fn mppi_paper_matches_the_firmware_bit_for_bit() {
    check("mppi-paper", config(FmPlannerKind::Mppi, FmSize::Paper), config::PAPER_STEPS);
}

#[test]
fn cfm_mcu_matches_the_firmware_bit_for_bit() {
    check("cfm-mcu", config(FmPlannerKind::CfmMppiStar, FmSize::Mcu), 10);
}

#[test]
fn cfm_paper_matches_the_firmware_bit_for_bit() {
    check("cfm-paper", config(FmPlannerKind::CfmMppiStar, FmSize::Paper), 2);
}

#[test]
fn mppi_samples_override_and_reset_repeat_the_episode() {
    let mut cfg = config(FmPlannerKind::Mppi, FmSize::Mcu);
    cfg.mppi_samples = 160; // the MCU default, spelled out
    assert_eq!(capi_lines(cfg, 3), expected("mppi-mcu")[..3]);
    // Reset with the same seed replays the same bits.
    let mut storage = Storage::new(1 << 16);
    let p = init(&cfg, &mut storage);
    let obs = FmObservation {
        robot: FmRobotState::default(),
        goal: FmVec2 { x: 6.0, y: 6.0 },
        humans: ptr::null(),
        human_count: 0,
    };
    let mut a = FmPlan::default();
    let mut b = FmPlan::default();
    // SAFETY: valid handle, observation and plans; no sequence buffer.
    unsafe {
        assert_eq!(fm_planner_plan(p, &obs, &mut a, ptr::null_mut(), 0), FmError::Ok);
        assert_eq!(fm_planner_reset(p, config::SEED), FmError::Ok);
        assert_eq!(fm_planner_plan(p, &obs, &mut b, ptr::null_mut(), 0), FmError::Ok);
    }
    assert_eq!((a.control.x.to_bits(), a.control.y.to_bits()), (b.control.x.to_bits(), b.control.y.to_bits()));
    assert_eq!(a.sequence_len, FM_HORIZON);
}

#[test]
fn every_planner_and_robot_plans() {
    let obs_humans = [FmHuman { pos: FmVec2 { x: 2.0, y: 2.0 }, vel: FmVec2 { x: -0.5, y: 0.0 } }];
    for planner in [FmPlannerKind::Mppi, FmPlannerKind::Cfm, FmPlannerKind::CfmMppi, FmPlannerKind::CfmMppiStar] {
        for dynamics in [FmDynamics::Unicycle, FmDynamics::DoubleIntegrator, FmDynamics::SingleIntegrator] {
            let cfg = FmConfig {
                planner: planner as u32,
                size: FmSize::Mcu as u32,
                dynamics: dynamics as u32,
                mppi_samples: 8,
                seed: 1,
                ..FmConfig::default()
            };
            // SAFETY: valid config.
            let mut storage = Storage::new(unsafe { fm_planner_size(&cfg) });
            let p = init(&cfg, &mut storage);
            // SAFETY: valid handle.
            let name = unsafe { CStr::from_ptr(fm_planner_name(p)) }.to_str().unwrap().to_owned();
            let obs = FmObservation {
                robot: FmRobotState::default(),
                goal: FmVec2 { x: 6.0, y: 6.0 },
                humans: obs_humans.as_ptr(),
                human_count: 1,
            };
            let mut plan = FmPlan::default();
            let mut seq = [FmVec2::default(); 4];
            // SAFETY: valid handle, observation, plan and a 4-entry buffer.
            let e = unsafe { fm_planner_plan(p, &obs, &mut plan, seq.as_mut_ptr(), seq.len()) };
            assert_eq!(e, FmError::Ok, "{name} {dynamics:?}");
            assert_eq!(plan.sequence_len, FM_HORIZON, "the whole length is reported, 4 copied");
            assert_eq!(seq[0], plan.control);
            assert!(plan.control.x.abs() <= 2.0 && plan.control.y.abs() <= 2.0);
        }
    }
}

#[test]
fn bad_input_is_refused_with_the_right_error() {
    let cfg = config(FmPlannerKind::CfmMppiStar, FmSize::Mcu);
    // SAFETY (whole test): every pointer is NULL, or valid for what it is passed as; the
    // misaligned ones point into a live buffer.
    unsafe {
        let size = fm_planner_size(&cfg);
        assert!(size > 0 && fm_planner_align(&cfg) <= FM_STORAGE_ALIGN);
        assert_eq!(fm_planner_size(ptr::null()), 0);
        let mut bad = cfg;
        bad.planner = 9;
        assert_eq!(fm_planner_size(&bad), 0);

        let mut storage = Storage::new(size + 16);
        let mut p: *mut FmPlanner = ptr::null_mut();
        let s = storage.ptr();
        let n = storage.len();
        assert_eq!(fm_planner_init(ptr::null_mut(), n, &cfg, ptr::null(), 0, &mut p), FmError::NullPointer);
        assert_eq!(fm_planner_init(s, n, ptr::null(), ptr::null(), 0, &mut p), FmError::NullPointer);
        assert_eq!(fm_planner_init(s, n, &cfg, ptr::null(), 0, ptr::null_mut()), FmError::NullPointer);
        assert_eq!(fm_planner_init(s, size - 1, &cfg, ptr::null(), 0, &mut p), FmError::StorageTooSmall);
        assert_eq!(
            fm_planner_init(s.cast::<u8>().add(1).cast(), n - 1, &cfg, ptr::null(), 0, &mut p),
            FmError::Misaligned
        );
        assert_eq!(fm_planner_init(s, n, &bad, ptr::null(), 0, &mut p), FmError::InvalidArgument);
        for (field, value) in [(1usize, 7u32), (2, 3)] {
            let mut c = cfg;
            if field == 1 {
                c.size = value
            } else {
                c.dynamics = value
            }
            assert_eq!(fm_planner_init(s, n, &c, ptr::null(), 0, &mut p), FmError::InvalidArgument);
        }
        // A corrupt model blob, and a NULL blob with a length.
        let mut blob = flowmppi_models::MLP_H128_INT8.to_vec();
        blob[100] ^= 1;
        assert_eq!(fm_planner_init(s, n, &cfg, blob.as_ptr(), blob.len(), &mut p), FmError::InvalidModel);
        assert_eq!(fm_planner_init(s, n, &cfg, b"FMVF".as_ptr(), 4, &mut p), FmError::InvalidModel);
        assert_eq!(fm_planner_init(s, n, &cfg, ptr::null(), 10, &mut p), FmError::NullPointer);
        assert!(p.is_null(), "no handle after a failed init");
        // The storage of a failed init is not a planner.
        assert_eq!(fm_planner_reset(s.cast(), 0), FmError::InvalidHandle);

        // An f32 blob loads too.
        let f32_blob = flowmppi_models::MLP_H128_F32;
        assert_eq!(fm_planner_init(s, n, &cfg, f32_blob.as_ptr(), f32_blob.len(), &mut p), FmError::Ok);
        assert_eq!(fm_planner_deinit(p), FmError::Ok);

        let p = init(&cfg, &mut storage);
        let humans = [FmHuman::default(); 2];
        let good = FmObservation {
            robot: FmRobotState::default(),
            goal: FmVec2 { x: 6.0, y: 6.0 },
            humans: humans.as_ptr(),
            human_count: 0,
        };
        let mut plan = FmPlan { cost: -1.0, ..FmPlan::default() };
        let mut seq = [FmVec2::default(); FM_HORIZON];
        let sp = seq.as_mut_ptr();
        let nan_robot = FmObservation { robot: FmRobotState { heading: f32::NAN, ..good.robot }, ..good };
        assert_eq!(fm_planner_plan(p, &nan_robot, &mut plan, sp, FM_HORIZON), FmError::InvalidRobotState);
        let inf_goal = FmObservation { goal: FmVec2 { x: f32::INFINITY, y: 0.0 }, ..good };
        assert_eq!(fm_planner_plan(p, &inf_goal, &mut plan, sp, FM_HORIZON), FmError::InvalidGoal);
        assert_eq!(plan.cost, -1.0, "the plan is left alone on an error");
        let null_humans = FmObservation { humans: ptr::null(), human_count: 3, ..good };
        assert_eq!(fm_planner_plan(p, &null_humans, &mut plan, sp, FM_HORIZON), FmError::NullPointer);
        let odd_humans = FmObservation { humans: humans.as_ptr().cast::<u8>().add(2).cast(), human_count: 1, ..good };
        assert_eq!(fm_planner_plan(p, &odd_humans, &mut plan, sp, FM_HORIZON), FmError::Misaligned);
        let huge = FmObservation { human_count: usize::MAX, ..good };
        assert_eq!(fm_planner_plan(p, &huge, &mut plan, sp, FM_HORIZON), FmError::InvalidArgument);
        assert_eq!(fm_planner_plan(p, ptr::null(), &mut plan, sp, FM_HORIZON), FmError::NullPointer);
        assert_eq!(fm_planner_plan(p, &good, ptr::null_mut(), sp, FM_HORIZON), FmError::NullPointer);
        assert_eq!(fm_planner_plan(p, &good, &mut plan, ptr::null_mut(), 1), FmError::NullPointer);
        assert_eq!(fm_planner_plan(ptr::null_mut(), &good, &mut plan, sp, FM_HORIZON), FmError::NullPointer);
        // NaN humans are the core's business: dropped (position) or held still (velocity).
        let nan_humans = [FmHuman { pos: FmVec2 { x: f32::NAN, y: 0.0 }, vel: FmVec2::default() }; 2];
        let with_nan = FmObservation { humans: nan_humans.as_ptr(), human_count: 2, ..good };
        assert_eq!(fm_planner_plan(p, &with_nan, &mut plan, sp, FM_HORIZON), FmError::Ok);
        // The planner stays usable after errors.
        assert_eq!(fm_planner_plan(p, &good, &mut plan, sp, FM_HORIZON), FmError::Ok);
        assert!(plan.cost.is_finite());

        assert_eq!(fm_planner_deinit(p), FmError::Ok);
        assert_eq!(fm_planner_plan(p, &good, &mut plan, sp, FM_HORIZON), FmError::InvalidHandle);
        assert_eq!(fm_planner_deinit(p), FmError::InvalidHandle);
        assert!(fm_planner_name(p).is_null());
        assert_eq!(fm_planner_reset(p, 1), FmError::InvalidHandle);
    }
}

#[test]
fn heap_planners_are_created_and_freed() {
    let cfg = config(FmPlannerKind::CfmMppiStar, FmSize::Paper);
    let mut p: *mut FmPlanner = ptr::null_mut();
    // SAFETY: valid config and out pointer; the handle is freed once.
    unsafe {
        assert_eq!(fm_planner_new(&cfg, ptr::null(), 0, &mut p), FmError::Ok);
        assert_eq!(CStr::from_ptr(fm_planner_name(p)).to_str().unwrap(), "cfm-mppi-star");
        assert_eq!(fm_planner_deinit(p), FmError::InvalidHandle, "heap planners are freed, not de-initialised");
        assert_eq!(fm_planner_free(p), FmError::Ok);
        // Caller storage is never freed.
        let mut storage = Storage::new(fm_planner_size(&cfg));
        let q = init(&cfg, &mut storage);
        assert_eq!(fm_planner_free(q), FmError::InvalidHandle);
        assert_eq!(fm_planner_deinit(q), FmError::Ok);
        assert_eq!(fm_planner_free(ptr::null_mut()), FmError::Ok);
        let mut bad = cfg;
        bad.dynamics = 77;
        assert_eq!(fm_planner_new(&bad, ptr::null(), 0, &mut p), FmError::InvalidArgument);
    }
}

#[test]
fn every_error_has_a_message() {
    for code in 0..=14 {
        // SAFETY: static NUL-terminated strings.
        let m = unsafe { CStr::from_ptr(fm_error_message(code)) }.to_str().unwrap();
        assert!(!m.is_empty() && m != "unknown error", "{code}");
    }
    // SAFETY: as above.
    let unknown = unsafe { CStr::from_ptr(fm_error_message(-3)) }.to_str().unwrap();
    assert_eq!(unknown, "unknown error");
    // The core's words for the core's errors.
    // SAFETY: as above.
    let m = unsafe { CStr::from_ptr(fm_error_message(FmError::InvalidRobotState as i32)) };
    assert_eq!(m.to_str().unwrap(), flowmppi_core::Error::InvalidRobotState.to_string());
    // SAFETY: as above.
    let v = unsafe { CStr::from_ptr(fm_version()) };
    assert_eq!(v.to_str().unwrap(), env!("CARGO_PKG_VERSION"));
}

#[test]
fn mcu_planners_fit_an_mcu() {
    // On this (64-bit) host; the 32-bit MCU needs a little less.
    for (planner, limit) in [(FmPlannerKind::Mppi, 64 << 10), (FmPlannerKind::CfmMppiStar, 256 << 10)] {
        let cfg = config(planner, FmSize::Mcu);
        // SAFETY: valid config.
        let size = unsafe { fm_planner_size(&cfg) };
        assert!(size < limit, "{planner:?}: {size} bytes");
    }
}
