//! "cfm-mcu": CFM-MPPI* on the int8 mlp-h128 model; see `flowmppi_firmware::cfm_config`.
#![no_std]
#![no_main]

use core::mem::MaybeUninit;
use flowmppi_firmware::cfm_config::{self, CfmMcu};
use panic_semihosting as _;

static BLOB: &[u8] = include_bytes!("../../../models/mlp-h128.fmb");

#[cortex_m_rt::entry]
fn main() -> ! {
    flowmppi_firmware::run("cfm-mcu", cfm_config::MCU_STEPS, || {
        let slot = cortex_m::singleton!(: MaybeUninit<CfmMcu> = MaybeUninit::uninit())?;
        Some(cfm_config::cfm_mcu(slot, BLOB).expect("model blob loads"))
    })
}
