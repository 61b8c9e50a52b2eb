//! The firmware side of the instruction-counting plugin (`marker.c`): functions whose
//! addresses (`arm-none-eabi-nm`) go to the plugin as `mark=` arguments, in this order. Each body differs from the others (one, two and three
//! NOPs), so that the linker folds none of them into another's address.

/// Marks the start of a counted region (`mark=` index 0).
#[no_mangle]
#[inline(never)]
pub extern "C" fn count_begin() {
    cortex_m::asm::nop();
}

/// Marks the end of a counted region (index 1).
#[no_mangle]
#[inline(never)]
pub extern "C" fn count_end() {
    cortex_m::asm::nop();
    cortex_m::asm::nop();
}

/// Marks a point inside a counted region (index 2), to count its second part apart.
#[no_mangle]
#[inline(never)]
pub extern "C" fn count_split() {
    cortex_m::asm::nop();
    cortex_m::asm::nop();
    cortex_m::asm::nop();
}

/// Runs `f` between [`count_begin`] and [`count_end`].
#[inline(always)]
pub fn counted<R>(f: impl FnOnce() -> R) -> R {
    count_begin();
    let r = f();
    count_end();
    r
}
