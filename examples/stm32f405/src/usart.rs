//! USART1 of the STM32F405, transmit only, polled, 115,200 baud on PA9 (alternate function
//! 7): where a board prints. Under QEMU's netduinoplus2 it is the serial port `-nographic`
//! puts on stdio (QEMU models no RCC or GPIO: those writes are ignored there).

use core::fmt;
use core::ptr::{read_volatile, write_volatile};

const BASE: usize = 0x4001_1000;
const SR: usize = BASE;
const DR: usize = BASE + 0x04;
const BRR: usize = BASE + 0x08;
const CR1: usize = BASE + 0x0c;
/// RCC_AHB1ENR: GPIOA's clock (bit 0).
const RCC_AHB1ENR: usize = 0x4002_3830;
/// RCC_APB2ENR: USART1's clock (bit 4).
const RCC_APB2ENR: usize = 0x4002_3844;
const GPIOA_MODER: usize = 0x4002_0000;
const GPIOA_AFRH: usize = 0x4002_0024;
/// Bits per second.
pub const BAUD: u32 = 115_200;
/// Reads of TXE before a byte is dropped: at 115,200 baud a byte takes 87 us, a few thousand
/// reads; a transmitter that never frees its register must not stop the firmware.
const TXE_POLLS: u32 = 100_000;

fn modify(addr: usize, clear: u32, set: u32) {
    // SAFETY: RCC, GPIOA and USART1 registers of the STM32F405's memory map, written only by
    // `Usart1::new`, before any other use of them.
    #[allow(unsafe_code)]
    unsafe {
        let v = read_volatile(addr as *const u32);
        write_volatile(addr as *mut u32, (v & !clear) | set);
    }
}

/// The transmitter, enabled by [`Usart1::new`].
pub struct Usart1;

impl Usart1 {
    /// Clocks GPIOA and USART1, gives PA9 to the USART, and enables the transmitter at
    /// [`BAUD`] for an APB2 clock of `apb2` Hz (16x oversampling: BRR = apb2 / baud).
    pub fn new(apb2: u32) -> Self {
        modify(RCC_AHB1ENR, 0, 1);
        modify(RCC_APB2ENR, 0, 1 << 4);
        modify(GPIOA_MODER, 0b11 << 18, 0b10 << 18);
        modify(GPIOA_AFRH, 0xf << 4, 7 << 4);
        modify(BRR, 0xffff, (apb2 + BAUD / 2) / BAUD);
        modify(CR1, 0, (1 << 13) | (1 << 3));
        Usart1
    }

    fn put(&mut self, b: u8) {
        // SAFETY: USART1's status and data registers; TXE (bit 7) says the data register is
        // free for the next byte.
        #[allow(unsafe_code)]
        unsafe {
            if (0..TXE_POLLS).any(|_| read_volatile(SR as *const u32) & (1 << 7) != 0) {
                write_volatile(DR as *mut u32, b as u32);
            }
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
