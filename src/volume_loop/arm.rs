//! The volume loop in Thumb-2 assembly for hard-float Cortex-M (ARMv7E-M and up): the same
//! operations as the portable loop, in the same order and with the same roundings, so the
//! results are bit for bit its (the golden `hash volume` rows, computed on the host and under
//! QEMU, show it). `VMLA.F32` and `VMLS.F32` round their product before the add or subtract
//! (ARMv7-M ARM, A7.7.50 and A7.7.51), so `a - b * c` stays two roundings as in Rust.
//!
//! 102 instructions a tetrahedron, of which 100 are its own and 2 the loop's:
//! - 4 loads of the indices, 1 of the rest volume, 1 of the term's `k_v` and `c_v` (`VLDM`),
//!   4 `MLA` for the position addresses, 4 `VLDM` of positions;
//! - 9 subtractions for the edges, 18 for the three gradients (`VMUL`, `VMLS` a component),
//!   3 for `D = e1 . g1`, 6 for `g_1 + g_2 + g_3`;
//! - 4 adds and 4 `VLDM` for the velocities, 12 for the rate (`VMUL`, 8 `VMLA`, 3 `VMLS`);
//! - 6 for the scalar, `VDIV` among them;
//! - 4 x 6 to add the force into each corner (the address, `VLDM`, 3 `VMLA` or `VMLS`, `VSTM`).
//!
//! The aim of 80 would need the velocities gone (an undamped term: 81) or the state's
//! arrays interleaved, one address a node.

#![allow(unsafe_code)]

use crate::math::Vec3;
use crate::tetrahedron::Tetrahedron;
use crate::volume::VolumeTerm;

/// `count` tetrahedra from `tets` with their terms from `terms`, positions `x`, velocities
/// `v`, forces `f` (one `Vec3` a node). Registers in the loop: r0 the next tetrahedron, r1 the
/// end, r2 the positions, r3 velocities minus positions (bytes), r4 forces minus positions,
/// r5 = 12 (bytes a `Vec3`), r6 the next term, r7-r10 the corners' positions, r12 scratch;
/// s0-s11 the corners (positions, edges, velocities, forces in turn), s12-s20 the gradients
/// `g_1..g_3`, s21 `D` then the scalar's numerator, s22-s24 their sum, s25 = 6, s26 = 36,
/// s27 the rest volume, s28 `k_v`, s29 `c_v`, s30 the rate then the scalar, s31 scratch.
///
/// # Safety
/// Every tetrahedron's nodes index all three node arrays, `count` tetrahedra and terms are
/// readable, and `f` is not aliased.
#[unsafe(naked)]
pub(super) unsafe extern "C" fn volume_loop(
    tets: *const Tetrahedron,
    count: usize,
    x: *const Vec3,
    v: *const Vec3,
    f: *mut Vec3,
    terms: *const VolumeTerm,
) {
    // SAFETY: AAPCS: the arguments in r0..r3 and on the stack; r4-r10 and s16-s31 are saved
    // and restored, everything else written is caller-saved. No memory but the caller's
    // arrays.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "push {{r4-r10, lr}}",
        "ldr r4, [sp, #32]",
        "ldr r6, [sp, #36]",
        "vpush {{s16-s31}}",
        "subs r4, r4, r2",
        "subs r3, r3, r2",
        "movs r5, #12",
        "vmov.f32 s25, #6.0",
        "movw r12, #{c36_lo}",
        "movt r12, #{c36_hi}",
        "vmov s26, r12",
        // The end: r0 + 12 count.
        "add.w r1, r1, r1, lsl #1",
        "add.w r1, r0, r1, lsl #2",
        "cmp r0, r1",
        "beq 3f",
        "1:",
        "ldrh r7, [r0], #2",
        "ldrh r8, [r0], #2",
        "ldrh r9, [r0], #2",
        "ldrh r10, [r0], #2",
        "vldmia r0!, {{s27}}",
        "vldmia r6!, {{s28-s29}}",
        "mla r7, r7, r5, r2",
        "mla r8, r8, r5, r2",
        "mla r9, r9, r5, r2",
        "mla r10, r10, r5, r2",
        "vldmia r7, {{s0-s2}}",
        "vldmia r8, {{s3-s5}}",
        "vldmia r9, {{s6-s8}}",
        "vldmia r10, {{s9-s11}}",
        // e_a = x_a - x_0
        "vsub.f32 s3, s3, s0",
        "vsub.f32 s4, s4, s1",
        "vsub.f32 s5, s5, s2",
        "vsub.f32 s6, s6, s0",
        "vsub.f32 s7, s7, s1",
        "vsub.f32 s8, s8, s2",
        "vsub.f32 s9, s9, s0",
        "vsub.f32 s10, s10, s1",
        "vsub.f32 s11, s11, s2",
        // g1 = e2 x e3
        "vmul.f32 s12, s7, s11",
        "vmls.f32 s12, s8, s10",
        "vmul.f32 s13, s8, s9",
        "vmls.f32 s13, s6, s11",
        "vmul.f32 s14, s6, s10",
        "vmls.f32 s14, s7, s9",
        // g2 = e3 x e1
        "vmul.f32 s15, s10, s5",
        "vmls.f32 s15, s11, s4",
        "vmul.f32 s16, s11, s3",
        "vmls.f32 s16, s9, s5",
        "vmul.f32 s17, s9, s4",
        "vmls.f32 s17, s10, s3",
        // g3 = e1 x e2
        "vmul.f32 s18, s4, s8",
        "vmls.f32 s18, s5, s7",
        "vmul.f32 s19, s5, s6",
        "vmls.f32 s19, s3, s8",
        "vmul.f32 s20, s3, s7",
        "vmls.f32 s20, s4, s6",
        // D = e1 . g1
        "vmul.f32 s21, s3, s12",
        "vmla.f32 s21, s4, s13",
        "vmla.f32 s21, s5, s14",
        // sum = (g1 + g2) + g3
        "vadd.f32 s22, s12, s15",
        "vadd.f32 s22, s22, s18",
        "vadd.f32 s23, s13, s16",
        "vadd.f32 s23, s23, s19",
        "vadd.f32 s24, s14, s17",
        "vadd.f32 s24, s24, s20",
        // the velocities
        "add r12, r7, r3",
        "vldmia r12, {{s0-s2}}",
        "add r12, r8, r3",
        "vldmia r12, {{s3-s5}}",
        "add r12, r9, r3",
        "vldmia r12, {{s6-s8}}",
        "add r12, r10, r3",
        "vldmia r12, {{s9-s11}}",
        // rate = g1 . v1 + g2 . v2 + g3 . v3 - sum . v0, one running sum
        "vmul.f32 s30, s12, s3",
        "vmla.f32 s30, s13, s4",
        "vmla.f32 s30, s14, s5",
        "vmla.f32 s30, s15, s6",
        "vmla.f32 s30, s16, s7",
        "vmla.f32 s30, s17, s8",
        "vmla.f32 s30, s18, s9",
        "vmla.f32 s30, s19, s10",
        "vmla.f32 s30, s20, s11",
        "vmls.f32 s30, s22, s0",
        "vmls.f32 s30, s23, s1",
        "vmls.f32 s30, s24, s2",
        // s = (k (D - 6 V0) + c rate) / (36 V0)
        "vmul.f32 s31, s25, s27",
        "vsub.f32 s21, s21, s31",
        "vmul.f32 s21, s28, s21",
        "vmla.f32 s21, s29, s30",
        "vmul.f32 s31, s26, s27",
        "vdiv.f32 s30, s21, s31",
        // f0 += sum s; f_a -= g_a s
        "add r12, r7, r4",
        "vldmia r12, {{s0-s2}}",
        "vmla.f32 s0, s22, s30",
        "vmla.f32 s1, s23, s30",
        "vmla.f32 s2, s24, s30",
        "vstmia r12, {{s0-s2}}",
        "add r12, r8, r4",
        "vldmia r12, {{s3-s5}}",
        "vmls.f32 s3, s12, s30",
        "vmls.f32 s4, s13, s30",
        "vmls.f32 s5, s14, s30",
        "vstmia r12, {{s3-s5}}",
        "add r12, r9, r4",
        "vldmia r12, {{s6-s8}}",
        "vmls.f32 s6, s15, s30",
        "vmls.f32 s7, s16, s30",
        "vmls.f32 s8, s17, s30",
        "vstmia r12, {{s6-s8}}",
        "add r12, r10, r4",
        "vldmia r12, {{s9-s11}}",
        "vmls.f32 s9, s18, s30",
        "vmls.f32 s10, s19, s30",
        "vmls.f32 s11, s20, s30",
        "vstmia r12, {{s9-s11}}",
        "cmp r0, r1",
        "bne 1b",
        "3:",
        "vpop {{s16-s31}}",
        "pop {{r4-r10, pc}}",
        c36_lo = const 36.0f32.to_bits() & 0xffff,
        c36_hi = const 36.0f32.to_bits() >> 16,
    )
}
