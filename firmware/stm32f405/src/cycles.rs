//! The DWT cycle counter: core clock cycles, read around each tick and step. QEMU models no
//! cycle counter (CYCCNT reads 0), so under QEMU every figure is 0; on the chip they are the
//! measured worst cases.

use cortex_m::peripheral::{DCB, DWT};

/// Starts the counter (trace enabled in DEMCR, CYCCNTENA in DWT_CTRL).
pub fn enable(dcb: &mut DCB, dwt: &mut DWT) {
    dcb.enable_trace();
    dwt.enable_cycle_counter();
}

/// Cycles since the counter started, modulo 2^32 (25 s at 168 MHz: differences of two
/// reads are right across a wrap).
#[inline(always)]
pub fn now() -> u32 {
    DWT::cycle_count()
}
