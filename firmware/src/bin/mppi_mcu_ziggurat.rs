//! "mppi-mcu-ziggurat": "mppi-mcu" with the ziggurat normal generator; see
//! `flowmppi_firmware::config::mppi_mcu_ziggurat`.
#![no_std]
#![no_main]

use flowmppi_firmware::config::{self, MppiMcu};
use panic_semihosting as _;

#[cortex_m_rt::entry]
fn main() -> ! {
    flowmppi_firmware::run(
        "mppi-mcu-ziggurat",
        config::MCU_STEPS,
        || cortex_m::singleton!(: MppiMcu = config::mppi_mcu_ziggurat()),
    )
}
