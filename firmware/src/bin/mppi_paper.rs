//! "mppi-paper": the paper's MPPI baseline (32 humans, horizon 80, 2000 samples); see
//! `flowmppi_firmware::config`.
#![no_std]
#![no_main]

use flowmppi_firmware::config::{self, MppiPaper};
use panic_semihosting as _;

#[cortex_m_rt::entry]
fn main() -> ! {
    flowmppi_firmware::run(
        "mppi-paper",
        config::PAPER_STEPS,
        || cortex_m::singleton!(: MppiPaper = config::mppi_paper()),
    )
}
