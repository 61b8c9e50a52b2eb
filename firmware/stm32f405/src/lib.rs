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
use cortex_m::peripheral::{DCB, DWT};
use report::Out;
use stm32f4::stm32f405::{FLASH, GPIOA, RCC, USART1};

/// The chip as every firmware here starts it: the clock (168 MHz from the PLL, or what the
/// emulator gives), the output on USART1 (or defmt) and the cycle counter.
pub fn bring_up(
    (rcc, flash): (&RCC, &FLASH),
    (usart, gpioa): (USART1, &GPIOA),
    (dcb, dwt): (&mut DCB, &mut DWT),
) -> (Clock, Out) {
    let clock = clock::init(rcc, flash);
    let out = Out::new(usart, gpioa, rcc, clock.apb2);
    cycles::enable(dcb, dwt);
    (clock, out)
}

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
