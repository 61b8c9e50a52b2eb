//! The STM32F405 board support both firmwares share (the SysTick loop, `src/main.rs`, and the
//! RTIC 2 loop, `src/bin/rtic.rs`): the clock tree, the output (USART1 or defmt), the DWT
//! cycle counter, and the exit to QEMU or a debugger.
#![no_std]

pub mod clock;
pub mod cycles;
pub mod handoff;
pub mod report;
pub mod tick;
pub mod timebase;
#[cfg(not(feature = "defmt"))]
pub mod usart;

use clock::{Clock, Source};

/// Ends a run: exits QEMU or the debugger's session with success when `failures` is 0. On a
/// board running alone, semihosting's exit (a breakpoint a debugger or QEMU answers) would
/// fault, so there it sleeps.
pub fn finish(clock: &Clock, failures: u32) -> ! {
    if clock.source == Source::Emulated || debugger_attached() {
        cortex_m_semihosting::debug::exit(if failures == 0 {
            cortex_m_semihosting::debug::EXIT_SUCCESS
        } else {
            cortex_m_semihosting::debug::EXIT_FAILURE
        });
    }
    loop {
        cortex_m::asm::wfi();
    }
}

/// Whether a debugger holds the core (DHCSR's C_DEBUGEN).
fn debugger_attached() -> bool {
    // SAFETY: a read of the Debug Halting Control and Status Register, which reads change
    // nothing in.
    #[allow(unsafe_code)]
    unsafe {
        core::ptr::read_volatile(0xE000_EDF0 as *const u32) & 1 != 0
    }
}
