//! The STM32F405's clock tree set for 168 MHz: the PLL from the 16 MHz internal oscillator
//! (HSI / 16 x 336 / 2; 48 MHz for USB by / 7), AHB 168 MHz, APB1 42 MHz, APB2 84 MHz,
//! five flash wait states. From HSI, not a crystal, so it needs nothing of the board.
//!
//! Through the PAC (`stm32f4`), not `stm32f4xx-hal`: the HAL's `freeze` waits for the PLL
//! without bound, and here every wait is bounded. A PLL that does not lock within [`POLLS`]
//! reads leaves the chip on the HSI at 16 MHz, and says so. QEMU models no RCC (its
//! registers read 0, where a real chip's control register reads at least HSION and HSIRDY
//! after reset): then nothing is written and the clock is the emulated board's, whose SysTick
//! runs at 168 MHz.

use stm32f4::stm32f405::{FLASH, RCC};

/// Reads of a ready flag before giving up: far more than the PLL's lock time (about 100 us)
/// at the HSI's 16 MHz.
pub const POLLS: u32 = 100_000;

/// Where the core clock comes from.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The PLL locked and drives SYSCLK.
    Pll,
    /// The PLL did not lock within [`POLLS`] reads: still on the 16 MHz HSI.
    Hsi,
    /// No RCC to program (an emulator): the board's own clock.
    Emulated,
}

/// The clocks the firmware runs at.
#[derive(Clone, Copy)]
pub struct Clock {
    /// Core clock and SysTick's (Hz).
    pub sysclk: u32,
    /// APB1's timer clock, TIM2's (Hz): twice APB1's when APB1 is divided.
    pub apb1_timers: u32,
    /// APB2's clock, USART1's (Hz).
    pub apb2: u32,
    /// Where it comes from.
    pub source: Source,
}

/// 168 MHz: AHB / 1, APB1 / 4 (timers x 2), APB2 / 2.
const FAST: Clock = Clock {
    sysclk: 168_000_000,
    apb1_timers: 84_000_000,
    apb2: 84_000_000,
    source: Source::Pll,
};

impl Clock {
    /// What `Source` says, for the log.
    pub fn name(&self) -> &'static str {
        match self.source {
            Source::Pll => "PLL from HSI",
            Source::Hsi => "HSI (the PLL did not lock)",
            Source::Emulated => "emulated (no RCC)",
        }
    }
}

/// Whether `ready` holds within [`POLLS`] reads.
fn wait(ready: impl Fn() -> bool) -> bool {
    (0..POLLS).any(|_| ready())
}

/// Sets the clocks for 168 MHz, once, at start-up.
pub fn init(rcc: &RCC, flash: &FLASH) -> Clock {
    if rcc.cr().read().bits() == 0 {
        return Clock {
            source: Source::Emulated,
            ..FAST
        };
    }
    let hsi = Clock {
        sysclk: 16_000_000,
        apb1_timers: 16_000_000,
        apb2: 16_000_000,
        source: Source::Hsi,
    };
    // Wait states before the clock rises; the prescalers before the switch, so that no bus
    // ever runs over its limit.
    flash.acr().write(|w| {
        w.latency().ws5();
        w.prften().set_bit();
        w.icen().set_bit();
        w.dcen().set_bit()
    });
    rcc.cfgr().write(|w| {
        w.hpre().div1();
        w.ppre1().div4();
        w.ppre2().div2()
    });
    // PLLM 16 (1 MHz in), PLLN 336 (336 MHz VCO), PLLP / 2 (168 MHz), PLLQ 7 (48 MHz).
    rcc.pllcfgr().write(|w| {
        w.pllsrc().hsi();
        w.pllp().div2();
        // SAFETY: PLLM 16, PLLN 336 and PLLQ 7 are within their fields' valid ranges
        // (2..=63, 50..=432, 2..=15; RM0090 6.3.2).
        #[allow(unsafe_code)]
        unsafe {
            w.pllm().bits(16);
            w.plln().bits(336);
            w.pllq().bits(7)
        }
    });
    rcc.cr().modify(|_, w| w.pllon().set_bit());
    if !wait(|| rcc.cr().read().pllrdy().bit_is_set()) {
        rcc.cr().modify(|_, w| w.pllon().clear_bit());
        rcc.cfgr().reset();
        return hsi;
    }
    rcc.cfgr().modify(|_, w| w.sw().pll());
    if !wait(|| rcc.cfgr().read().sws().is_pll()) {
        rcc.cfgr().reset();
        return hsi;
    }
    FAST
}
