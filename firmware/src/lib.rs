//! flowmppi-core on a Cortex-M7: the replay harness shared by the firmware binaries.
//!
//! Each binary in `src/bin/` builds one planner configuration of [`config`] and calls
//! [`run`], which
//! 1. paints the stack (from the end of `.uninit` to just below the current stack pointer),
//! 2. builds the planner in a static (`.bss`) and replays the embedded scenario
//!    (`scenario.bin`, format in [`scenario`]): one `plan()` per recorded observation,
//! 3. counts the instructions of each `plan()` call with SysTick (see [`Counter`]),
//! 4. prints one line per step (control bits, cost bits, sequence hash, instructions), a
//!    line of section sizes and stack high-water marks (building the planner, `plan()`
//!    alone, the rest), and
//!    a summary line with the medians, the larger stack high-water mark and the image's static
//!    RAM and flash (from the linker's section symbols), all through semihosting,
//! 5. exits through semihosting: status 0, or 1 on any planner or scenario error (and on a
//!    panic, through `panic-semihosting`).
//!
//! The summary line format is fixed (`firmware/measure.sh` and CI parse it):
//! `fw config=<name> steps=<n> instr_median=<n> instr_max=<n> stack_bytes=<n> static_ram=<n> flash=<n>`.
#![no_std]

pub mod cfm_config;
pub mod config;
pub mod scenario;

use core::fmt::Write;
use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::{SCB, SYST, syst::SystClkSource};
use cortex_m_rt::exception;
use cortex_m_semihosting::{debug, hio};
use flowmppi_core::{Human, Planner};

/// The recorded scenario every configuration replays (written by `flowmppi firmware-scenario`).
pub static SCENARIO: &[u8] = include_bytes!("../scenario.bin");

/// Most humans one recorded step may hold.
pub const MAX_HUMANS: usize = 64;

/// Most steps one run measures.
pub const MAX_STEPS: usize = 32;

/// SysTick clock of QEMU's MPS2 boards (the core clock, `SYSCLK_FRQ`), Hz.
pub const SYSCLK_HZ: u32 = 25_000_000;

/// With `-icount shift=0` one instruction advances virtual time by exactly 1 ns, so one
/// SysTick tick of the 25 MHz core clock is 40 instructions.
pub const INSTR_PER_TICK: u64 = 1_000_000_000 / SYSCLK_HZ as u64;

const RELOAD: u32 = 0x00ff_ffff;
static WRAPS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// A deterministic instruction counter: SysTick from the core clock under `-icount shift=0`,
/// its 24-bit down-counter extended by counting reloads in the SysTick exception.
///
/// Resolution is one tick = [`INSTR_PER_TICK`] instructions; the count includes the few
/// instructions of the SysTick handler (one run per 2^24 ticks, about 0.67 G instructions).
pub struct Counter {
    syst: SYST,
}

impl Counter {
    /// Starts SysTick from the core clock, counting down from 2^24 − 1, interrupt on reload.
    pub fn start(mut syst: SYST) -> Self {
        syst.disable_counter();
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_interrupt();
        syst.enable_counter();
        // After `clear_current` the counter reads 0 until its first tick loads the reload
        // value; start counting from there.
        while SYST::get_current() == 0 {}
        WRAPS.store(0, Ordering::Relaxed);
        Self { syst }
    }

    /// Ticks since [`Counter::start`].
    pub fn ticks(&self) -> u64 {
        let _ = &self.syst;
        cortex_m::interrupt::free(|_| {
            let wraps = WRAPS.load(Ordering::Relaxed);
            let current = SYST::get_current();
            // A reload that happened before `current` was read but whose exception has not
            // run yet (interrupts are masked here): count it.
            let wraps = if SCB::is_pendst_pending() && current > RELOAD / 2 { wraps + 1 } else { wraps };
            u64::from(wraps) * (u64::from(RELOAD) + 1) + u64::from(RELOAD - current)
        })
    }

    /// Instructions since [`Counter::start`], to [`INSTR_PER_TICK`].
    pub fn instructions(&self) -> u64 {
        self.ticks() * INSTR_PER_TICK
    }
}

/// Iterations of the calibration loop of [`calibrate`].
pub const CALIBRATION_LOOPS: u32 = 1_000_000;

/// Runs a loop of exactly `2·CALIBRATION_LOOPS + 1` instructions (`mov`, then `subs`/`bne`
/// pairs) and returns what the [`Counter`] measured for it, so that every run shows how
/// exact the count is.
#[inline(never)]
pub fn calibrate(counter: &Counter) -> u64 {
    let t0 = counter.ticks();
    // SAFETY: register-only loop, no memory access; r0 is declared clobbered.
    unsafe {
        core::arch::asm!(
            "mov r0, {n}",
            "2:",
            "subs r0, r0, #1",
            "bne 2b",
            n = in(reg) CALIBRATION_LOOPS,
            out("r0") _,
            options(nomem, nostack),
        );
    }
    (counter.ticks() - t0) * INSTR_PER_TICK
}

unsafe extern "C" {
    static _stack_start: u32;
    static _stack_end: u32;
    static __stext: u32;
    static __etext: u32;
    static __srodata: u32;
    static __erodata: u32;
    static __sdata: u32;
    static __edata: u32;
    static __sidata: u32;
    static __sbss: u32;
    static __ebss: u32;
    static __suninit: u32;
    static __euninit: u32;
}

macro_rules! sym {
    ($s:ident) => {
        // Only the address of a linker symbol is taken, never its value (safe since Rust 1.82).
        &raw const $s as usize
    };
}

const PAINT: u32 = 0xdead_c0de;

/// Fills the free stack (from `_stack_end` to 256 bytes below the current stack pointer)
/// with a pattern.
#[inline(never)]
pub fn paint_stack() {
    let lo = sym!(_stack_end);
    let hi = cortex_m::register::msp::read() as usize - 256;
    let mut p = lo;
    while p < hi {
        // SAFETY: [lo, hi) is unused stack: below the live frames, above all statics.
        unsafe { core::ptr::write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
}

/// Bytes of stack used since [`paint_stack`]: from the stack top down to the lowest word
/// that no longer holds the pattern.
#[inline(never)]
pub fn stack_high_water() -> usize {
    let lo = sym!(_stack_end);
    let top = sym!(_stack_start);
    let mut p = lo;
    // SAFETY: reads of the stack area only.
    while p < top && unsafe { core::ptr::read_volatile(p as *const u32) } == PAINT {
        p += 4;
    }
    top - p
}

/// The image's section sizes in bytes, from the linker symbols of `cortex-m-rt`'s `link.x`.
#[derive(Debug, Clone, Copy)]
pub struct Sections {
    /// Vector table and `.text` (flash).
    pub text: usize,
    /// `.rodata` (flash), the embedded scenario and model blobs included.
    pub rodata: usize,
    /// `.data` (RAM, with its initial image in flash).
    pub data: usize,
    /// `.bss` (RAM), the planner included.
    pub bss: usize,
    /// `.uninit` (RAM).
    pub uninit: usize,
}

impl Sections {
    /// Reads the linker symbols.
    pub fn get() -> Self {
        Self {
            text: sym!(__etext),
            rodata: sym!(__erodata) - sym!(__srodata),
            data: sym!(__edata) - sym!(__sdata),
            bss: sym!(__ebss) - sym!(__sbss),
            uninit: sym!(__euninit) - sym!(__suninit),
        }
    }

    /// RAM taken before the stack: `.data + .bss + .uninit`.
    pub fn static_ram(&self) -> usize {
        self.data + self.bss + self.uninit
    }

    /// Flash: everything from address 0 (vector table) to the end of `.data`'s load image.
    pub fn flash(&self) -> usize {
        sym!(__sidata) + self.data
    }
}

/// A line of at most 256 bytes, formatted without allocation.
pub struct Line {
    buf: [u8; 256],
    len: usize,
}

impl Line {
    /// An empty line.
    pub const fn new() -> Self {
        Self { buf: [0; 256], len: 0 }
    }

    /// The text so far.
    pub fn as_str(&self) -> &str {
        core::str::from_utf8(&self.buf[..self.len]).unwrap_or("<utf8>")
    }
}

impl Default for Line {
    fn default() -> Self {
        Self::new()
    }
}

impl Write for Line {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let b = s.as_bytes();
        let end = self.len.checked_add(b.len()).filter(|&e| e <= self.buf.len()).ok_or(core::fmt::Error)?;
        self.buf[self.len..end].copy_from_slice(b);
        self.len = end;
        Ok(())
    }
}

fn emit(line: &Line) {
    if let Ok(mut out) = hio::hstdout() {
        let _ = out.write_all(line.as_str().as_bytes());
        let _ = out.write_all(b"\n");
    }
}

macro_rules! say {
    ($($arg:tt)*) => {{
        let mut l = Line::new();
        let _ = write!(l, $($arg)*);
        emit(&l);
    }};
}

fn fail(name: &str, what: core::fmt::Arguments<'_>) -> ! {
    say!("fw config={name} error: {what}");
    debug::exit(debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}

/// Calls `build` in a frame of its own, so that a planner built on the stack before its move
/// into the static does not stay in [`run`]'s frame.
#[inline(never)]
fn build_outlined<P: 'static>(build: impl FnOnce() -> Option<&'static mut P>) -> Option<&'static mut P> {
    build()
}

/// Replays the first `steps` steps of [`SCENARIO`] through the planner that `build` puts in a
/// static, prints the results and exits QEMU. Never returns.
pub fn run<P: Planner + 'static>(name: &str, steps: usize, build: impl FnOnce() -> Option<&'static mut P>) -> ! {
    paint_stack();
    let cp = cortex_m::Peripherals::take().unwrap_or_else(|| fail(name, format_args!("peripherals taken")));
    let counter = Counter::start(cp.SYST);
    let calib = calibrate(&counter);
    say!("fw calibration config={name} loop_instr={} measured_instr={calib}", 2 * u64::from(CALIBRATION_LOOPS) + 1);
    let scenario = scenario::Scenario::parse(SCENARIO).unwrap_or_else(|e| fail(name, format_args!("scenario: {e:?}")));
    if steps > scenario.len() || steps > MAX_STEPS {
        fail(name, format_args!("{steps} steps asked, scenario has {}", scenario.len()));
    }
    let planner = build_outlined(build).unwrap_or_else(|| fail(name, format_args!("planner already built")));
    // Stack high-water marks: start-up and building the planner; each plan() alone
    // (repainted before each call); everything else (output, scenario decoding).
    let stack_build = stack_high_water();
    let mut stack_plan = 0usize;
    let mut stack_other = 0usize;
    say!("fw config={name} planner={} scenario_steps={} replayed={steps}", planner.name(), scenario.len());

    let mut humans = [Human::default(); MAX_HUMANS];
    let mut it = scenario.steps();
    let mut instr = [0u64; MAX_STEPS];
    for (k, slot) in instr.iter_mut().enumerate().take(steps) {
        let obs = match it.next_into(&mut humans) {
            Ok(Some(o)) => o,
            Ok(None) => fail(name, format_args!("scenario ended at step {k}")),
            Err(e) => fail(name, format_args!("scenario step {k}: {e:?}")),
        };
        stack_other = stack_other.max(stack_high_water());
        paint_stack();
        let t0 = counter.ticks();
        let result = planner.plan(&obs);
        let t1 = counter.ticks();
        stack_plan = stack_plan.max(stack_high_water());
        *slot = (t1 - t0) * INSTR_PER_TICK;
        match result {
            Ok(plan) => {
                let mut l = Line::new();
                let _ = config::write_step(&mut l, k, &plan);
                let _ = write!(l, " instr={}", *slot);
                emit(&l);
            }
            Err(e) => fail(name, format_args!("plan at step {k}: {e:?}")),
        }
    }
    let stack_other = stack_other.max(stack_high_water());
    let stack = stack_build.max(stack_plan).max(stack_other);
    let s = Sections::get();
    let sorted = &mut instr[..steps];
    sorted.sort_unstable();
    let median = sorted.get(steps.saturating_sub(1) / 2).copied().unwrap_or(0);
    let max = sorted.last().copied().unwrap_or(0);
    say!(
        "fw sections config={name} text={} rodata={} data={} bss={} uninit={} stack_build={stack_build} \
         stack_plan={stack_plan} stack_other={stack_other}",
        s.text,
        s.rodata,
        s.data,
        s.bss,
        s.uninit
    );
    say!(
        "fw config={name} steps={steps} instr_median={median} instr_max={max} stack_bytes={stack} static_ram={} flash={}",
        s.static_ram(),
        s.flash()
    );
    debug::exit(debug::EXIT_SUCCESS);
    #[allow(clippy::empty_loop)]
    loop {}
}
