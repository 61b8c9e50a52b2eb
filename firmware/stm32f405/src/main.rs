//! springmesh on an STM32F405 (Cortex-M4F at 168 MHz, 1 MiB of flash, 128 KiB of RAM): the
//! chip's memory map, its clock set for 168 MHz, and a haptic loop from SysTick at 1 kHz.
//!
//! It prints, over USART1 as a board would (or by defmt over RTT with `--features defmt`):
//! the clock it runs on; the golden hashes of the square, tetrahedral and contact scenarios
//! (the host's rows); then, for position Verlet and for position Verlet with refined lengths,
//! 1,000 ticks of the haptic scenario (`scenarios/src/haptic.rs`: the coarse baked lobe read
//! from flash, pressed by a probe on a scripted path), its probe touching the nodes and then
//! the surface (the proxy, on the lobe's baked boundary), each with its state hash (the
//! host's `haptic` and `proxy` rows), the periods missed and the longest tick in periods, the worst DWT cycle
//! counts of a tick and of a step, and the peak stack from the reset stack pointer, painted
//! before SysTick starts so that the handlers' frames count; last, the hash of the stiff
//! scenario (`scenarios/src/stiff.rs`: the lobe at 30 kPa with the volume terms, stepped
//! implicitly at 10 ms with its 2 kN/m coupling in the solve), the host's `stiff` row.
//!
//! SysTick, not TIM2: QEMU 7.2's TIM2 model arms each update about the elapsed time late, so
//! it cannot keep 1 kHz (see docs/firmware.md).
//!
//! `cargo qemu` in this folder runs it under QEMU's netduinoplus2; `cargo hw` flashes a board
//! through a debug probe and prints by defmt (`.cargo/config.toml`: probe-rs, flip-link).
#![no_std]
#![no_main]

#[cfg(feature = "defmt")]
use defmt_rtt as _;
#[cfg(not(feature = "defmt"))]
use panic_halt as _;
#[cfg(feature = "defmt")]
use panic_probe as _;

mod ticker;

use cortex_m_rt::entry;
use springmesh_scenarios::golden::{self, ContactScenario, SquareScenario, TetScenario};
use springmesh_scenarios::stiff::{self, Stiff};
use springmesh_scenarios::{haptic, stack};
use springmesh_stm32f405::report::Out;
use springmesh_stm32f405::{say, tick};

/// The golden scenarios' storage, one static.
struct Goldens {
    square: SquareScenario,
    tet: TetScenario,
    contact: ContactScenario,
}

impl Goldens {
    const fn new() -> Self {
        Goldens {
            square: SquareScenario::new(),
            tet: TetScenario::new(),
            contact: ContactScenario::new(),
        }
    }
}

type Scenario<G> = fn(&mut G, usize) -> Result<u64, springmesh::Error>;

/// Prints `name`'s hash under every integrator; returns the failures.
fn hashes<G>(out: &mut Out, name: &str, run: Scenario<G>, g: &mut G) -> u32 {
    let mut failures = 0;
    for (k, method) in golden::METHODS.iter().enumerate() {
        match run(g, k) {
            Ok(h) => say!(out, "hash {} {} {:016x}", name, method, h),
            Err(_) => failures += 1,
        }
    }
    failures
}

#[entry]
fn main() -> ! {
    static mut GOLDEN: Goldens = Goldens::new();
    static mut STIFF: Stiff = Stiff::new();
    // Everything below main's frame: start-up, the golden scenarios.
    let painted = stack::paint();
    // SAFETY: the only code that touches the chip's peripherals; steal() instead of take()
    // keeps take()'s unwrap out.
    #[allow(unsafe_code)]
    let dp = unsafe { stm32f4::stm32f405::Peripherals::steal() };
    // SAFETY: the only code that touches the core peripherals; steal() instead of take()
    // keeps take()'s unwrap out.
    #[allow(unsafe_code)]
    let mut cp = unsafe { cortex_m::Peripherals::steal() };
    let (clock, mut out) = springmesh_stm32f405::bring_up(
        (&dp.RCC, &dp.FLASH),
        (dp.USART1, &dp.GPIOA),
        (&mut cp.DCB, &mut cp.DWT),
    );
    say!(out, "clock {} Hz, {}", clock.sysclk, clock.name());

    let mut failures = hashes(&mut out, "square", golden::square, &mut GOLDEN.square);
    failures += hashes(&mut out, "tet", golden::tet, &mut GOLDEN.tet);
    failures += hashes(&mut out, "contact", golden::contact, &mut GOLDEN.contact);
    say!(
        out,
        "golden scenarios: peak stack {} B from the reset stack pointer",
        painted.used_from_reset()
    );

    match haptic::lobe_coarse::MESH.mesh() {
        Ok(mesh) => {
            for (scenario, touch) in haptic::TOUCHES {
                for (k, method) in haptic::METHODS.iter().enumerate() {
                    if !tick::timed(touch, k) {
                        match ticker::untimed(k, touch) {
                            Ok(h) => say!(out, "hash {} {} {:016x}", scenario, method, h),
                            Err(_) => failures += 1,
                        }
                        continue;
                    }
                    // SysTick is stopped: nothing runs below this frame but the loop it counts.
                    let painted = stack::paint();
                    match ticker::run(&mut cp.SYST, &mut cp.SCB, clock.sysclk, mesh, k, touch) {
                        Ok((r, h)) => {
                            say!(out, "hash {} {} {:016x}", scenario, method, h);
                            say!(
                                out,
                                "{} {}: {} nodes {} springs, {} ticks at 1 kHz, {} periods missed, longest tick {}.{:03} periods, {} errors, worst tick {} cycles, worst step {} cycles, peak force {} uN, peak stack {} B",
                                scenario,
                                method,
                                mesh.node_count(),
                                mesh.spring_count(),
                                r.ticks,
                                r.missed,
                                r.worst_permille / 1000,
                                r.worst_permille % 1000,
                                r.errors,
                                r.worst_tick,
                                r.worst_step,
                                r.peak_force,
                                painted.used_from_reset()
                            );
                            failures += r.missed + r.errors + (r.ticks != haptic::TICKS) as u32;
                        }
                        Err(_) => failures += 1,
                    }
                }
            }
        }
        Err(_) => failures += 1,
    }
    let painted = stack::paint();
    match stiff::run(STIFF) {
        Ok((h, _)) => say!(out, "hash stiff implicit_euler {:016x}", h),
        Err(_) => failures += 1,
    }
    match stiff::run_two_rate(STIFF) {
        Ok((h, _)) => say!(out, "hash stiff two_rate {:016x}", h),
        Err(_) => failures += 1,
    }
    match stiff::run_pipelined(STIFF) {
        Ok((h, _)) => say!(out, "hash stiff pipelined {:016x}", h),
        Err(_) => failures += 1,
    }
    say!(
        out,
        "stiff scenario: peak stack {} B from the reset stack pointer",
        painted.used_from_reset()
    );
    say!(out, "done, {} failures", failures);
    springmesh_stm32f405::finish(&clock, failures)
}
