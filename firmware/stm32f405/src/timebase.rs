//! The 1 kHz timebases of the RTIC loop: TIM2 on the chip, SysTick under QEMU (whose TIM2
//! re-arms each update about the elapsed time late, so it cannot keep 1 kHz). Each tells,
//! at the end of a tick, whether the next period began before the tick ended (a late tick)
//! and how far into its period the tick ended.

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use stm32f4::stm32f405::{RCC, TIM2};

/// Where a tick ended.
#[derive(Clone, Copy)]
pub struct End {
    /// Whether the next period began while the tick ran.
    pub late: bool,
    /// Timer counts from the start of the tick's period to its end, a period added when late.
    pub length: u64,
}

/// SysTick at 1 kHz of the core clock.
pub struct SysTickBase {
    syst: SYST,
    period: u32,
}

impl SysTickBase {
    /// Starts SysTick at 1 kHz of a `sysclk` Hz core clock; its interrupt is the tick.
    pub fn start(mut syst: SYST, sysclk: u32) -> Self {
        let period = sysclk / 1000;
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(period - 1);
        syst.clear_current();
        syst.enable_interrupt();
        syst.enable_counter();
        SysTickBase { syst, period }
    }

    /// Counts a period.
    pub fn period(&self) -> u32 {
        self.period
    }

    /// Called first in the tick: reads COUNTFLAG, which clears it, so that the next wrap is
    /// seen (SysTick's pending bit clears by itself as its handler is entered).
    pub fn begin(&mut self) {
        self.syst.has_wrapped();
    }

    /// Called last in the tick.
    pub fn end(&mut self) -> End {
        // SysTick counts down from the reload: the counts since the period began.
        let into = (self.period - 1).saturating_sub(SYST::get_current()) as u64;
        let late = self.syst.has_wrapped();
        End {
            late,
            length: into + late as u64 * self.period as u64,
        }
    }
}

/// TIM2 at 1 kHz of APB1's timer clock, counting up.
pub struct Tim2Base {
    tim: TIM2,
    period: u32,
}

impl Tim2Base {
    /// Clocks TIM2 and starts it at 1 kHz of a `clock` Hz timer clock, its update interrupt
    /// enabled (RTIC unmasks TIM2 in the NVIC, as its task binds it).
    pub fn start(tim: TIM2, rcc: &RCC, clock: u32) -> Self {
        let period = clock / 1000;
        rcc.apb1enr().modify(|_, w| w.tim2en().set_bit());
        tim.psc().write(|w| w.psc().set(0));
        tim.arr().write(|w| w.arr().set(period - 1));
        // Load the prescaler and the reload now, then clear the update that caused.
        tim.egr().write(|w| w.ug().set_bit());
        tim.sr().write(|w| w.uif().clear_bit());
        tim.dier().write(|w| w.uie().set_bit());
        tim.cr1().write(|w| w.cen().set_bit());
        Tim2Base { tim, period }
    }

    /// Counts a period.
    pub fn period(&self) -> u32 {
        self.period
    }

    /// Called first in the tick: acknowledges the update, so that the next one is seen.
    pub fn begin(&mut self) {
        self.tim.sr().write(|w| w.uif().clear_bit());
    }

    /// Called last in the tick.
    pub fn end(&mut self) -> End {
        let into = self.tim.cnt().read().bits() as u64;
        let late = self.tim.sr().read().uif().bit_is_set();
        End {
            late,
            length: into + late as u64 * self.period as u64,
        }
    }
}
