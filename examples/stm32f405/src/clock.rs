//! The STM32F405's clock tree set for 168 MHz: the PLL from the 16 MHz internal oscillator
//! (HSI / 16 x 336 / 2; 48 MHz for USB by / 7), AHB 168 MHz, APB1 42 MHz, APB2 84 MHz,
//! five flash wait states. From HSI, not a crystal, so it needs nothing of the board.
//!
//! Every wait is bounded: a PLL that does not lock within [`POLLS`] reads leaves the chip on
//! the HSI at 16 MHz, and says so. QEMU models no RCC (its registers read 0, where a real
//! chip's control register reads at least HSION and HSIRDY after reset): then nothing is
//! written and the clock is the emulated board's, whose SysTick runs at 168 MHz.

use core::ptr::{read_volatile, write_volatile};

const RCC: usize = 0x4002_3800;
const RCC_CR: usize = RCC;
const RCC_PLLCFGR: usize = RCC + 0x04;
const RCC_CFGR: usize = RCC + 0x08;
const FLASH_ACR: usize = 0x4002_3c00;

const CR_PLLON: u32 = 1 << 24;
const CR_PLLRDY: u32 = 1 << 25;
/// PLLM 16 (1 MHz in), PLLN 336 (336 MHz VCO), PLLP / 2 (168 MHz: field 0), source HSI
/// (bit 22 clear), PLLQ 7.
const PLLCFGR: u32 = 16 | (336 << 6) | (7 << 24);
/// AHB / 1, APB1 / 4, APB2 / 2.
const CFGR_PRESCALERS: u32 = (0b101 << 10) | (0b100 << 13);
const CFGR_SW_PLL: u32 = 0b10;
const CFGR_SWS_PLL: u32 = 0b10 << 2;
/// Five wait states (168 MHz at 2.7 to 3.6 V), prefetch and both caches on.
const ACR: u32 = 5 | (1 << 8) | (1 << 9) | (1 << 10);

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
    /// APB2's clock, USART1's (Hz).
    pub apb2: u32,
    /// Where it comes from.
    pub source: Source,
}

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

fn read(addr: usize) -> u32 {
    // SAFETY: addresses of the STM32F405's RCC and flash interface registers, which a read
    // does not change.
    #[allow(unsafe_code)]
    unsafe {
        read_volatile(addr as *const u32)
    }
}

fn write(addr: usize, value: u32) {
    // SAFETY: as in `read`; called only from `init`, before anything else uses the clocks.
    #[allow(unsafe_code)]
    unsafe {
        write_volatile(addr as *mut u32, value)
    }
}

/// Whether `flag` comes up in `addr` within [`POLLS`] reads.
fn wait(addr: usize, mask: u32, want: u32) -> bool {
    (0..POLLS).any(|_| read(addr) & mask == want)
}

/// Sets the clocks for 168 MHz, once, at start-up.
pub fn init() -> Clock {
    if read(RCC_CR) == 0 {
        return Clock {
            sysclk: 168_000_000,
            apb2: 84_000_000,
            source: Source::Emulated,
        };
    }
    let hsi = Clock {
        sysclk: 16_000_000,
        apb2: 16_000_000,
        source: Source::Hsi,
    };
    // Wait states before the clock rises; the prescalers before the switch, so that no bus
    // ever runs over its limit.
    write(FLASH_ACR, ACR);
    write(RCC_CFGR, CFGR_PRESCALERS);
    write(RCC_PLLCFGR, PLLCFGR);
    write(RCC_CR, read(RCC_CR) | CR_PLLON);
    if !wait(RCC_CR, CR_PLLRDY, CR_PLLRDY) {
        write(RCC_CR, read(RCC_CR) & !CR_PLLON);
        write(RCC_CFGR, 0);
        return hsi;
    }
    write(RCC_CFGR, CFGR_PRESCALERS | CFGR_SW_PLL);
    if !wait(RCC_CFGR, 0b11 << 2, CFGR_SWS_PLL) {
        write(RCC_CFGR, 0);
        return hsi;
    }
    Clock {
        sysclk: 168_000_000,
        apb2: 84_000_000,
        source: Source::Pll,
    }
}
