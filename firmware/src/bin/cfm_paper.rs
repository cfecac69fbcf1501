//! "cfm-paper": CFM-MPPI* on the int8 mlp-h128 model; see `flowmppi_firmware::cfm_config`.
#![no_std]
#![no_main]

use core::mem::MaybeUninit;
use flowmppi_firmware::cfm_config::{self, CfmPaper};
use panic_semihosting as _;

static BLOB: &[u8] = include_bytes!("../../../models/mlp-h128.fmb");

#[cortex_m_rt::entry]
fn main() -> ! {
    flowmppi_firmware::run("cfm-paper", cfm_config::PAPER_STEPS, || {
        let slot = cortex_m::singleton!(: MaybeUninit<CfmPaper> = MaybeUninit::uninit())?;
        Some(cfm_config::cfm_paper(slot, BLOB).expect("model blob loads"))
    })
}
