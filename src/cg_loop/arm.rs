//! The conjugate-gradient loops in Thumb-2 assembly for hard-float Cortex-M (ARMv7E-M and up).
//!
//! The same operations as the portable loops, in the same order and with the same roundings,
//! so the results are bit for bit theirs (the stiff scenario's golden hashes, computed on the
//! host and under QEMU, show it); each `a + b c` a `VMUL.F32` and a `VADD.F32`, as in
//! [`block_loop`](crate::block_loop). A node: the dot product 10 instructions (2 `VLDM`, 5 for
//! the product, the add and the loop's 2), the update 28 (4 `VLDM` and 2 `VSTM` of `u`, `p`,
//! `r` and `q`, 12 for the two steps, 5 for `|r|^2`, the inverse's load, its product and the
//! sum, and the loop's 2), the direction 18.

#![allow(unsafe_code)]

use crate::math::Vec3;

/// `sum a_i . b_i` over `count` nodes, from `-0`.
///
/// # Safety
/// `a` and `b` hold `count` elements.
#[unsafe(naked)]
pub(super) unsafe extern "C" fn dot(count: usize, a: *const Vec3, b: *const Vec3) -> f32 {
    // SAFETY: AAPCS: the arguments in r0..r2, the result in s0; only r0..r2, r12 and s0..s9
    // are written, all caller-saved. No memory but the caller's arrays, read.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "mov r12, #0x80000000",
        "vmov s0, r12",
        "cmp r0, #0",
        "beq 2f",
        "1:",
        "vldmia r1!, {{s2-s4}}",
        "vldmia r2!, {{s5-s7}}",
        "vmul.f32 s8, s2, s5",
        "vmul.f32 s9, s3, s6",
        "vadd.f32 s8, s8, s9",
        "vmul.f32 s9, s4, s7",
        "vadd.f32 s8, s8, s9",
        "vadd.f32 s0, s0, s8",
        "subs r0, r0, #1",
        "bne 1b",
        "2:",
        "bx lr",
    )
}

/// `u += alpha p`, `r += (-alpha) q` and the sum of `|r_i|^2 inv_i` from `+0` over `count`
/// nodes.
///
/// # Safety
/// Every array holds `count` elements, and `u` and `r` are not aliased.
#[unsafe(naked)]
pub(super) unsafe extern "C" fn update(
    count: usize,
    u: *mut Vec3,
    r: *mut Vec3,
    p: *const Vec3,
    q: *const Vec3,
    inverse: *const f32,
    alpha: f32,
) -> f32 {
    // SAFETY: AAPCS: `count`, `u` and `r` in r0..r2, `p` in r3, `q` and `inverse` on the
    // stack, `alpha` in s0, the result in s0; r4 and r5 are saved and restored, everything
    // else written (r0..r3, r12, s0..s10) is caller-saved. No memory but the caller's arrays.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "push {{r4, r5}}",
        "ldrd r4, r5, [sp, #8]",
        "vneg.f32 s1, s0",
        "mov.w r12, #0",
        "vmov s2, r12",
        "cmp r0, #0",
        "beq 2f",
        "1:",
        // u += p alpha
        "vldmia r1, {{s3-s5}}",
        "vldmia r3!, {{s6-s8}}",
        "vmul.f32 s6, s6, s0",
        "vadd.f32 s3, s3, s6",
        "vmul.f32 s7, s7, s0",
        "vadd.f32 s4, s4, s7",
        "vmul.f32 s8, s8, s0",
        "vadd.f32 s5, s5, s8",
        "vstmia r1!, {{s3-s5}}",
        // r += q (-alpha)
        "vldmia r2, {{s3-s5}}",
        "vldmia r4!, {{s6-s8}}",
        "vmul.f32 s6, s6, s1",
        "vadd.f32 s3, s3, s6",
        "vmul.f32 s7, s7, s1",
        "vadd.f32 s4, s4, s7",
        "vmul.f32 s8, s8, s1",
        "vadd.f32 s5, s5, s8",
        "vstmia r2!, {{s3-s5}}",
        // rz += |r|^2 inv
        "vmul.f32 s9, s3, s3",
        "vmul.f32 s10, s4, s4",
        "vadd.f32 s9, s9, s10",
        "vmul.f32 s10, s5, s5",
        "vadd.f32 s9, s9, s10",
        "vldmia r5!, {{s10}}",
        "vmul.f32 s9, s9, s10",
        "vadd.f32 s2, s2, s9",
        "subs r0, r0, #1",
        "bne 1b",
        "2:",
        "vmov.f32 s0, s2",
        "pop {{r4, r5}}",
        "bx lr",
    )
}

/// `p = (r inv + p beta) live` over `count` nodes.
///
/// # Safety
/// Every array holds `count` elements, and `p` is not aliased.
#[unsafe(naked)]
pub(super) unsafe extern "C" fn direction(
    count: usize,
    p: *mut Vec3,
    r: *const Vec3,
    inverse: *const f32,
    beta: f32,
    live: f32,
) {
    // SAFETY: AAPCS: the pointers and count in r0..r3, `beta` and `live` in s0 and s1; only
    // r0..r3 and s0..s8 are written, all caller-saved. No memory but the caller's arrays.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "cmp r0, #0",
        "beq 2f",
        "1:",
        "vldmia r2!, {{s2-s4}}",
        "vldmia r3!, {{s5}}",
        "vldmia r1, {{s6-s8}}",
        "vmul.f32 s2, s2, s5",
        "vmul.f32 s3, s3, s5",
        "vmul.f32 s4, s4, s5",
        "vmul.f32 s6, s6, s0",
        "vmul.f32 s7, s7, s0",
        "vmul.f32 s8, s8, s0",
        "vadd.f32 s2, s2, s6",
        "vadd.f32 s3, s3, s7",
        "vadd.f32 s4, s4, s8",
        "vmul.f32 s2, s2, s1",
        "vmul.f32 s3, s3, s1",
        "vmul.f32 s4, s4, s1",
        "vstmia r1!, {{s2-s4}}",
        "subs r0, r0, #1",
        "bne 1b",
        "2:",
        "bx lr",
    )
}
