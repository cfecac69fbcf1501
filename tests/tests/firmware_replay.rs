//! The firmware (`firmware/`, flowmppi-core on a Cortex-M7 under QEMU) and the host plan the
//! same recorded observations with the same planner configurations and must agree bit for bit.
//!
//! The host side replays `firmware/scenario.bin` through the configurations of
//! `firmware/src/config.rs` (included here by path, so const generics, parameters and seed are
//! the firmware's own) and writes each step's line with the same formatter
//! (`config::write_step`: control bits, cost bits, a hash of the whole planned sequence). It
//! compares them with
//! - the committed golden firmware output `firmware/expected/<config>.txt` (always), and
//! - a fresh firmware run in `$FLOWMPPI_FW_OUT/<config>.txt` when that variable is set
//!   (`.ci/run` sets it after `firmware/measure.sh` ran QEMU).
//!
//! After a change to flowmppi-core that changes results, regenerate the golden files and the
//! memory budget with `firmware/measure.sh --write` (needs qemu-system-arm).

use flowmppi_core::{Human, Planner};
use flowmppi_tests::on_big_stack;
use std::path::{Path, PathBuf};

#[allow(dead_code)]
#[path = "../../firmware/src/cfm_config.rs"]
mod cfm_config;
#[allow(dead_code)]
#[path = "../../firmware/src/config.rs"]
mod config;
#[allow(dead_code)]
#[path = "../../firmware/src/scenario.rs"]
mod scenario;

// The firmware's configuration types are the core's named ones (this fails to compile if not).
const _: fn(
    config::MppiMcu,
    config::MppiPaper,
) -> (flowmppi_core::planner::MppiMcu, flowmppi_core::planner::MppiPaper) = |a, b| (a, b);
const _: fn(
    cfm_config::CfmMcu,
    cfm_config::CfmPaper,
) -> (flowmppi_core::planner::CfmMcu<'static>, flowmppi_core::planner::CfmPaper<'static>) = |a, b| (a, b);

/// The model the CFM configurations embed (the firmware binaries include the same file).
static MLP_BLOB: &[u8] = include_bytes!("../../models/mlp-h128.fmb");

fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../firmware")
}

fn scenario_bytes() -> Vec<u8> {
    let p = firmware_dir().join("scenario.bin");
    std::fs::read(&p).unwrap_or_else(|e| panic!("reading {}: {e}", p.display()))
}

/// The host's lines for the first `steps` steps of the scenario.
fn host_lines<P: Planner>(planner: &mut P, steps: usize) -> Vec<String> {
    let bytes = scenario_bytes();
    let sc = scenario::Scenario::parse(&bytes).expect("firmware/scenario.bin is a valid FMSC file");
    assert!(steps <= sc.len(), "config replays {steps} steps, scenario has {}", sc.len());
    let mut it = sc.steps();
    let mut humans = vec![Human::default(); 256];
    (0..steps)
        .map(|k| {
            let obs = it.next_into(&mut humans).unwrap().unwrap();
            let plan = planner.plan(&obs).unwrap_or_else(|e| panic!("host plan at step {k}: {e:?}"));
            let mut line = String::new();
            config::write_step(&mut line, k, &plan).unwrap();
            line
        })
        .collect()
}

/// The step lines of a firmware output, without their instruction counts.
fn firmware_lines(text: &str) -> Vec<String> {
    text.lines()
        .filter(|l| l.starts_with("step="))
        .map(|l| l.split(" instr=").next().unwrap_or(l).to_string())
        .collect()
}

fn compare(config: &str, host: &[String], file: &Path) {
    let text = std::fs::read_to_string(file).unwrap_or_else(|e| panic!("reading {}: {e}", file.display()));
    let fw = firmware_lines(&text);
    assert_eq!(
        fw.len(),
        host.len(),
        "{config}: {} has {} step lines, the host made {} (regenerate with firmware/measure.sh --write)",
        file.display(),
        fw.len(),
        host.len()
    );
    for (h, f) in host.iter().zip(&fw) {
        assert_eq!(
            h,
            f,
            "{config}: host and firmware differ ({}); if flowmppi-core changed on purpose, regenerate with \
             firmware/measure.sh --write",
            file.display()
        );
    }
}

fn check(config: &str, host: &[String]) {
    compare(config, host, &firmware_dir().join("expected").join(format!("{config}.txt")));
    match std::env::var_os("FLOWMPPI_FW_OUT") {
        Some(dir) => compare(config, host, &PathBuf::from(dir).join(format!("{config}.txt"))),
        None => eprintln!(
            "firmware_replay {config}: FLOWMPPI_FW_OUT not set, compared with the committed golden output only \
             (run firmware/measure.sh with qemu-system-arm for a fresh firmware run)"
        ),
    }
}

#[test]
fn mppi_mcu_is_bit_identical_to_the_firmware() {
    let mut p = config::mppi_mcu();
    let host = host_lines(&mut p, config::MCU_STEPS);
    check("mppi-mcu", &host);
}

/// The ziggurat normal generator (eight interleaved xoshiro128++ streams, `libm` on its
/// slow paths) draws the same numbers on the Cortex-M7 as here.
#[test]
fn mppi_mcu_with_the_ziggurat_is_bit_identical_to_the_firmware() {
    let mut p = config::mppi_mcu_ziggurat();
    let host = host_lines(&mut p, config::MCU_STEPS);
    assert_ne!(host, host_lines(&mut config::mppi_mcu(), config::MCU_STEPS), "the generator changes the plans");
    check("mppi-mcu-ziggurat", &host);
}

#[test]
fn mppi_paper_is_bit_identical_to_the_firmware() {
    let mut p = config::mppi_paper();
    let host = host_lines(&mut p, config::PAPER_STEPS);
    check("mppi-paper", &host);
}

#[test]
fn cfm_mcu_is_bit_identical_to_the_firmware() {
    on_big_stack(|| {
        let mut slot = Box::new_uninit();
        let p = cfm_config::cfm_mcu(&mut slot, MLP_BLOB).unwrap();
        let host = host_lines(&mut *p, cfm_config::MCU_STEPS);
        check("cfm-mcu", &host);
    });
}

#[test]
fn cfm_paper_is_bit_identical_to_the_firmware() {
    on_big_stack(|| {
        let mut slot = Box::new_uninit();
        let p = cfm_config::cfm_paper(&mut slot, MLP_BLOB).unwrap();
        let host = host_lines(&mut *p, cfm_config::PAPER_STEPS);
        check("cfm-paper", &host);
    });
}

#[test]
fn scenario_file_round_trips_through_the_firmware_decoder() {
    let mut driver = config::mppi_mcu();
    let rec = flowmppi_host::firmware_scenario::record(5, 3, &mut driver).unwrap();
    let bytes = flowmppi_host::firmware_scenario::encode(5, &rec);
    let sc = scenario::Scenario::parse(&bytes).unwrap();
    assert_eq!((sc.len(), sc.seed()), (3, 5));
    let mut it = sc.steps();
    let mut humans = vec![Human::default(); 64];
    for r in &rec {
        let obs = it.next_into(&mut humans).unwrap().unwrap();
        assert_eq!((obs.robot, obs.goal, obs.humans), (r.robot, r.goal, &r.humans[..]));
    }
    assert!(it.next_into(&mut humans).unwrap().is_none());
    // Corrupt files are rejected, not misread.
    assert_eq!(scenario::Scenario::parse(&bytes[..bytes.len() - 1]).unwrap_err(), scenario::ScenarioError::Truncated);
    let mut extra = bytes.clone();
    extra.push(0);
    assert_eq!(scenario::Scenario::parse(&extra).unwrap_err(), scenario::ScenarioError::TrailingBytes);
    assert_eq!(
        scenario::Scenario::parse(b"XXXX\x01\0\0\0\0\0\0\0\0\0\0\0").unwrap_err(),
        scenario::ScenarioError::BadMagic
    );
    let mut few = vec![Human::default(); 1];
    assert!(matches!(sc.steps().next_into(&mut few), Err(scenario::ScenarioError::TooManyHumans(_))));
}
