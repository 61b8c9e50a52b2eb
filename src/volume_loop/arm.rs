//! The volume loop in Thumb-2 assembly for hard-float Cortex-M (ARMv7E-M and up): the same
//! operations as the portable loop, in the same order and with the same roundings, so the
//! results are bit for bit its (the golden `hash volume` rows, computed on the host and under
//! QEMU, show it). `VMLA.F32` and `VMLS.F32` round their product before the add or subtract
//! (ARMv7-M ARM, A7.7.50 and A7.7.51), so `a - b * c` stays two roundings as in Rust.
//!
//! 101 instructions a tetrahedron, of which 99 are its own and 2 the loop's:
//! - 4 loads of the indices, 1 of the rest volume, 1 of the term's `k_v` and `c_v` (`VLDM`),
//!   4 `MLA` for the position addresses, 4 `VLDM` of positions;
//! - 9 subtractions for the edges, 18 for the three gradients (`VMUL`, `VMLS` a component),
//!   4 for `D - D0 = -6 V0 + e1 . g1` as one running sum, 6 for `g_1 + g_2 + g_3`;
//! - 4 adds and 4 `VLDM` for the velocities, 12 for the rate (`VMUL`, 8 `VMLA`, 3 `VMLS`);
//! - 4 for the scalar, `VDIV` among them;
//! - 4 x 6 to add the force into each corner (the address, `VLDM`, 3 `VMLA` or `VMLS`, `VSTM`).
//!
//! Without dampers the velocities' 8, the rate's 12 and the damper's `VMLA` go: 80. With them,
//! fewer would need the state's three arrays interleaved, one address a node.
//!
//! Written for instructions: by `firmware/mps2-an386/cycles.py`'s model of the M4 (`VMLA` and
//! `VMLS` 3 cycles, `VDIV` 14) the loops take about 240 and 183 cycles a tetrahedron; a
//! `VMUL` and `VADD` for each of the 36 multiply-accumulates with dampers would take one cycle
//! less and one instruction more each.

#![allow(unsafe_code)]

use crate::math::Vec3;
use crate::tetrahedron::Tetrahedron;
use crate::volume::VolumeTerm;

/// The loads, the edges, the gradients `g_1..g_3` (s12-s20), `D - D0` (s21) and the
/// gradients' sum (s22-s24) of the tetrahedron at r0, whose term is at r6; both advanced.
/// 51 instructions.
macro_rules! gradients {
    () => {
        concat!(
            "ldrh r7, [r0], #2\n",
            "ldrh r8, [r0], #2\n",
            "ldrh r9, [r0], #2\n",
            "ldrh r10, [r0], #2\n",
            "vldmia r0!, {{s27}}\n",
            "vldmia r6!, {{s28-s29}}\n",
            "mla r7, r7, r5, r2\n",
            "mla r8, r8, r5, r2\n",
            "mla r9, r9, r5, r2\n",
            "mla r10, r10, r5, r2\n",
            "vldmia r7, {{s0-s2}}\n",
            "vldmia r8, {{s3-s5}}\n",
            "vldmia r9, {{s6-s8}}\n",
            "vldmia r10, {{s9-s11}}\n",
            // e_a = x_a - x_0
            "vsub.f32 s3, s3, s0\n",
            "vsub.f32 s4, s4, s1\n",
            "vsub.f32 s5, s5, s2\n",
            "vsub.f32 s6, s6, s0\n",
            "vsub.f32 s7, s7, s1\n",
            "vsub.f32 s8, s8, s2\n",
            "vsub.f32 s9, s9, s0\n",
            "vsub.f32 s10, s10, s1\n",
            "vsub.f32 s11, s11, s2\n",
            // g1 = e2 x e3
            "vmul.f32 s12, s7, s11\n",
            "vmls.f32 s12, s8, s10\n",
            "vmul.f32 s13, s8, s9\n",
            "vmls.f32 s13, s6, s11\n",
            "vmul.f32 s14, s6, s10\n",
            "vmls.f32 s14, s7, s9\n",
            // g2 = e3 x e1
            "vmul.f32 s15, s10, s5\n",
            "vmls.f32 s15, s11, s4\n",
            "vmul.f32 s16, s11, s3\n",
            "vmls.f32 s16, s9, s5\n",
            "vmul.f32 s17, s9, s4\n",
            "vmls.f32 s17, s10, s3\n",
            // g3 = e1 x e2
            "vmul.f32 s18, s4, s8\n",
            "vmls.f32 s18, s5, s7\n",
            "vmul.f32 s19, s5, s6\n",
            "vmls.f32 s19, s3, s8\n",
            "vmul.f32 s20, s3, s7\n",
            "vmls.f32 s20, s4, s6\n",
            // D - D0 = -6 V0 + e1 . g1, one running sum
            "vmul.f32 s21, s25, s27\n",
            "vmla.f32 s21, s3, s12\n",
            "vmla.f32 s21, s4, s13\n",
            "vmla.f32 s21, s5, s14\n",
            // sum = (g1 + g2) + g3
            "vadd.f32 s22, s12, s15\n",
            "vadd.f32 s22, s22, s18\n",
            "vadd.f32 s23, s13, s16\n",
            "vadd.f32 s23, s23, s19\n",
            "vadd.f32 s24, s14, s17\n",
            "vadd.f32 s24, s24, s20\n",
        )
    };
}

/// The velocities and the rate `dD/dt` (s30): 20 instructions.
macro_rules! rate {
    () => {
        concat!(
            // the velocities
            "add r12, r7, r3\n",
            "vldmia r12, {{s0-s2}}\n",
            "add r12, r8, r3\n",
            "vldmia r12, {{s3-s5}}\n",
            "add r12, r9, r3\n",
            "vldmia r12, {{s6-s8}}\n",
            "add r12, r10, r3\n",
            "vldmia r12, {{s9-s11}}\n",
            // rate = g1 . v1 + g2 . v2 + g3 . v3 - sum . v0, one running sum
            "vmul.f32 s30, s12, s3\n",
            "vmla.f32 s30, s13, s4\n",
            "vmla.f32 s30, s14, s5\n",
            "vmla.f32 s30, s15, s6\n",
            "vmla.f32 s30, s16, s7\n",
            "vmla.f32 s30, s17, s8\n",
            "vmla.f32 s30, s18, s9\n",
            "vmla.f32 s30, s19, s10\n",
            "vmla.f32 s30, s20, s11\n",
            "vmls.f32 s30, s22, s0\n",
            "vmls.f32 s30, s23, s1\n",
            "vmls.f32 s30, s24, s2\n",
        )
    };
}

/// The scalar `s = (k (D - D0) + c rate) / (36 V0)` into s30: 4 instructions.
macro_rules! damped_scalar {
    () => {
        concat!(
            // s = (k (D - D0) + c rate) / (36 V0)
            "vmul.f32 s21, s28, s21\n",
            "vmla.f32 s21, s29, s30\n",
            "vmul.f32 s31, s26, s27\n",
            "vdiv.f32 s30, s21, s31\n",
        )
    };
}

/// The scalar without the damper, `s = k (D - D0) / (36 V0)`, into s30: 3 instructions.
macro_rules! undamped_scalar {
    () => {
        concat!(
            "vmul.f32 s21, s28, s21\n",
            "vmul.f32 s31, s26, s27\n",
            "vdiv.f32 s30, s21, s31\n",
        )
    };
}

/// The force added into each corner: 24 instructions.
macro_rules! forces {
    () => {
        concat!(
            // f0 += sum s; f_a -= g_a s
            "add r12, r7, r4\n",
            "vldmia r12, {{s0-s2}}\n",
            "vmla.f32 s0, s22, s30\n",
            "vmla.f32 s1, s23, s30\n",
            "vmla.f32 s2, s24, s30\n",
            "vstmia r12, {{s0-s2}}\n",
            "add r12, r8, r4\n",
            "vldmia r12, {{s3-s5}}\n",
            "vmls.f32 s3, s12, s30\n",
            "vmls.f32 s4, s13, s30\n",
            "vmls.f32 s5, s14, s30\n",
            "vstmia r12, {{s3-s5}}\n",
            "add r12, r9, r4\n",
            "vldmia r12, {{s6-s8}}\n",
            "vmls.f32 s6, s15, s30\n",
            "vmls.f32 s7, s16, s30\n",
            "vmls.f32 s8, s17, s30\n",
            "vstmia r12, {{s6-s8}}\n",
            "add r12, r10, r4\n",
            "vldmia r12, {{s9-s11}}\n",
            "vmls.f32 s9, s18, s30\n",
            "vmls.f32 s10, s19, s30\n",
            "vmls.f32 s11, s20, s30\n",
            "vstmia r12, {{s9-s11}}\n",
        )
    };
}

/// Saves r4-r10 and s16-s31, reads the forces and the terms (fifth and sixth arguments), sets
/// r3, r4, r5, s25 = -6 and s26 = 36, and turns the count in r1 into the end pointer; then the
/// loop of `$body` from r0 to r1.
macro_rules! volume_loop {
    ($($body:expr),*) => {
        concat!(
            ".fpu fpv4-sp-d16\n",
            "push {{r4-r10, lr}}\n",
            "ldr r4, [sp, #32]\n",
            "ldr r6, [sp, #36]\n",
            "vpush {{s16-s31}}\n",
            "subs r4, r4, r2\n",
            "subs r3, r3, r2\n",
            "movs r5, #12\n",
            "vmov.f32 s25, #-6.0\n",
            // 36 = (-6)^2, exact.
            "vmul.f32 s26, s25, s25\n",
            // The end: r0 + 12 count.
            "add.w r1, r1, r1, lsl #1\n",
            "add.w r1, r0, r1, lsl #2\n",
            "cmp r0, r1\n",
            "beq 3f\n",
            "1:\n",
            $($body,)*
            "cmp r0, r1\n",
            "bne 1b\n",
            "3:\n",
            "vpop {{s16-s31}}\n",
            "pop {{r4-r10, pc}}\n",
        )
    };
}

/// `count` tetrahedra from `tets` with their terms from `terms`, positions `x`, velocities
/// `v`, forces `f` (one `Vec3` a node). Registers in the loop: r0 the next tetrahedron, r1 the
/// end, r2 the positions, r3 velocities minus positions (bytes), r4 forces minus positions,
/// r5 = 12 (bytes a `Vec3`), r6 the next term, r7-r10 the corners' positions, r12 scratch;
/// s0-s11 the corners (positions, edges, velocities, forces in turn), s12-s20 the gradients
/// `g_1..g_3`, s21 `D - D0` then the scalar's numerator, s22-s24 their sum, s25 = -6, s26 = 36,
/// s27 the rest volume, s28 `k_v`, s29 `c_v`, s30 the rate then the scalar, s31 scratch.
///
/// # Safety
/// Every tetrahedron's nodes index all three node arrays, `count` tetrahedra and terms are
/// readable, and `f` is not aliased.
#[unsafe(naked)]
pub(super) unsafe extern "C" fn damped_loop(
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
    core::arch::naked_asm!(volume_loop!(
        gradients!(),
        rate!(),
        damped_scalar!(),
        forces!()
    ),)
}

/// As [`damped_loop`] with every damper taken as zero: `v` is not read.
///
/// # Safety
/// As [`damped_loop`].
#[unsafe(naked)]
pub(super) unsafe extern "C" fn undamped_loop(
    tets: *const Tetrahedron,
    count: usize,
    x: *const Vec3,
    v: *const Vec3,
    f: *mut Vec3,
    terms: *const VolumeTerm,
) {
    // SAFETY: as `damped_loop`.
    core::arch::naked_asm!(volume_loop!(gradients!(), undamped_scalar!(), forces!()),)
}
