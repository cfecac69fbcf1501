//! "mppi-mcu": MPPI with 16 humans, horizon 80, 160 samples; see `flowmppi_firmware::config`.
#![no_std]
#![no_main]

use flowmppi_firmware::config::{self, MppiMcu};
use panic_semihosting as _;

#[cortex_m_rt::entry]
fn main() -> ! {
    flowmppi_firmware::run("mppi-mcu", config::MCU_STEPS, || cortex_m::singleton!(: MppiMcu = config::mppi_mcu()))
}
