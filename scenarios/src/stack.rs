//! Stack painting: how deep the stack went, measured on the chip itself.
//!
//! [`paint`] fills the free stack below the caller's frame (at most [`WINDOW`] bytes, down to
//! the end of the static data) with a pattern; afterwards the lowest word no longer holding
//! the pattern marks the deepest point reached ([`Painted::used`] below the painter,
//! [`Painted::used_from_reset`] from the reset stack pointer). [`measure`] does both
//! around one call with interrupts masked, so no exception frame is counted; a firmware that
//! wants its interrupts' stack counted too paints before it enables them.
//!
//! Linked by flip-link, the stack lies below the statics and flip-link moves `_stack_end` to
//! RAM's start and `_stack_start` to the statics' start, so the same painting measures it.

use core::ptr::{addr_of, read_volatile, write_volatile};

extern "C" {
    /// End of `.bss` and `.uninit`, from cortex-m-rt's linker script: the stack's floor.
    static _stack_end: u32;
    /// The reset stack pointer (the top of RAM), from cortex-m-rt's linker script.
    static _stack_start: u32;
}

const PAINT: u32 = 0x5AC4_5AC4;
/// The most stack (bytes) below the caller that a measurement covers.
pub const WINDOW: usize = 96 * 1024;

/// A painted stretch of free stack: `[bottom, top)`, below the painter's stack pointer `sp`.
pub struct Painted {
    sp: usize,
    bottom: usize,
    top: usize,
}

/// Paints the free stack below the caller's stack pointer. Nothing may run below that
/// pointer meanwhile but what the measurement is meant to count.
#[inline(always)]
pub fn paint() -> Painted {
    let sp = cortex_m::register::msp::read() as usize & !3;
    let floor = addr_of!(_stack_end) as usize;
    let bottom = floor.max(sp.saturating_sub(WINDOW));
    // Nothing lives below the stack pointer on Arm (no red zone), down to the floor.
    let top = sp - 16;
    let mut a = bottom;
    while a < top {
        // SAFETY: [bottom, top) is free stack, word-aligned, in RAM.
        unsafe { write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }
    Painted { sp, bottom, top }
}

impl Painted {
    /// The bytes of stack used below the painter's stack pointer since [`paint`].
    pub fn used(&self) -> u32 {
        self.sp.saturating_sub(self.deepest()) as u32
    }

    /// The peak stack since [`paint`], from the reset stack pointer: the frames of `main`
    /// and of everything above the painter included, as the chip's RAM must hold them.
    pub fn used_from_reset(&self) -> u32 {
        (addr_of!(_stack_start) as usize).saturating_sub(self.deepest()) as u32
    }

    /// The lowest address written since [`paint`].
    fn deepest(&self) -> usize {
        let mut a = self.bottom;
        // SAFETY: as in `paint`; reads only.
        while a < self.top && unsafe { read_volatile(a as *const u32) } == PAINT {
            a += 4;
        }
        a
    }
}

/// Runs `f` with interrupts masked; returns its result and the bytes of stack it used below
/// the caller's stack pointer.
#[inline(always)]
pub fn measure<R>(f: impl FnOnce() -> R) -> (R, u32) {
    cortex_m::interrupt::free(|_| {
        let painted = paint();
        let r = f();
        (r, painted.used())
    })
}
