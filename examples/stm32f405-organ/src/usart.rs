//! USART1 of the STM32F405, transmit only, polled, 115,200 baud on PA9 (alternate function
//! 7): where a board prints. Under QEMU's netduinoplus2 it is the serial port `-nographic`
//! puts on stdio (QEMU models no RCC or GPIO: those writes are ignored there).

use core::fmt;
use stm32f4::stm32f405::{GPIOA, RCC, USART1};

/// Bits per second.
pub const BAUD: u32 = 115_200;
/// Reads of TXE before a byte is dropped: at 115,200 baud a byte takes 87 us, a few thousand
/// reads; a transmitter that never frees its register must not stop the firmware.
const TXE_POLLS: u32 = 100_000;

/// The transmitter, enabled by [`Usart1::new`].
pub struct Usart1 {
    usart: USART1,
}

impl Usart1 {
    /// Clocks GPIOA and USART1, gives PA9 to the USART, and enables the transmitter at
    /// [`BAUD`] for an APB2 clock of `apb2` Hz (16x oversampling: BRR = apb2 / baud).
    pub fn new(usart: USART1, gpioa: &GPIOA, rcc: &RCC, apb2: u32) -> Self {
        rcc.ahb1enr().modify(|_, w| w.gpioaen().set_bit());
        rcc.apb2enr().modify(|_, w| w.usart1en().set_bit());
        gpioa.moder().modify(|_, w| w.moder9().alternate());
        gpioa.afrh().modify(|_, w| w.afrh9().af7());
        let brr = (apb2 + BAUD / 2) / BAUD;
        usart.brr().write(|w| {
            w.div_mantissa().set((brr >> 4) as u16);
            w.div_fraction().set((brr & 0xf) as u8)
        });
        usart.cr1().modify(|_, w| {
            w.ue().set_bit();
            w.te().set_bit()
        });
        Usart1 { usart }
    }

    fn put(&mut self, b: u8) {
        if (0..TXE_POLLS).any(|_| self.usart.sr().read().txe().bit_is_set()) {
            self.usart.dr().write(|w| w.dr().set(b as u16));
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
