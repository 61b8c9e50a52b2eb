//! USART1 of the STM32F405, transmit only, polled: where a board prints. Under QEMU's
//! netduinoplus2 it is the serial port `-nographic` puts on stdio.

use core::fmt;

const BASE: usize = 0x4001_1000;
const SR: usize = BASE;
const DR: usize = BASE + 0x04;
const CR1: usize = BASE + 0x0c;
/// RCC_APB2ENR: the USART1 clock (bit 4). QEMU does not model the RCC; the write is harmless.
const RCC_APB2ENR: usize = 0x4002_3844;

/// The transmitter, enabled by [`Usart1::new`].
pub struct Usart1;

impl Usart1 {
    /// Clocks and enables the transmitter (UE, TE) at the reset divider (on the chip, set BRR
    /// for the clock in use; QEMU ignores it).
    pub fn new() -> Self {
        // SAFETY: the RCC and USART1 registers of the STM32F405's memory map, written once
        // here, before any other use of them.
        #[allow(unsafe_code)]
        unsafe {
            let en = core::ptr::read_volatile(RCC_APB2ENR as *const u32);
            core::ptr::write_volatile(RCC_APB2ENR as *mut u32, en | (1 << 4));
            core::ptr::write_volatile(CR1 as *mut u32, (1 << 13) | (1 << 3));
        }
        Usart1
    }

    fn put(&mut self, b: u8) {
        // SAFETY: USART1's status and data registers; TXE (bit 7) says the data register is
        // free for the next byte.
        #[allow(unsafe_code)]
        unsafe {
            while core::ptr::read_volatile(SR as *const u32) & (1 << 7) == 0 {}
            core::ptr::write_volatile(DR as *mut u32, b as u32);
        }
    }
}

impl fmt::Write for Usart1 {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        for b in s.bytes() {
            self.put(b);
        }
        Ok(())
    }
}
