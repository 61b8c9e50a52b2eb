//! The spring loops in Thumb-2 assembly for hard-float Cortex-M (ARMv7E-M and up).
//!
//! The same operations as [`Spring::force`](crate::spring::Spring::force) and
//! `Spring::force_refined`, in the same order and with the same roundings, so the results are
//! bit for bit the portable loop's (the golden hashes, computed on the host and under QEMU,
//! show it). `VMLA.F32` rounds its product before the add (ARMv7-M ARM, A7.7.50), so
//! `a + b * c` stays two roundings as in Rust.
//!
//! Why assembly: stable Rust exposes no FPU target feature on these targets, so `VSQRT.F32` is
//! reachable only through a call, which makes LLVM spill the loop's live values around it; and
//! the portable loop's index checks and address arithmetic cost another 20 instructions a spring.
//! Here an exact spring is 47 instructions, 49 with the loop's own (not unrolled: the exact
//! loop is written for instructions and flash):
//! 2 loads of the indices, 1 of rest length, stiffness and damping (`VLDM`), 2 `MLA` for the
//! node addresses, 2 adds for the velocities, 4 `VLDM` of positions and velocities, 6
//! subtractions, 3 for the squared length, `VSQRT`, the length floor's add, `VDIV`, 3 for the
//! unit vector, 3 for the damper's `w . n`, 3 for the scalar force, 3 for the force vector, and
//! 2 x 6 to add it into both nodes (`VLDM`, 3 adds, `VSTM` and the address).
//!
//! The refined loops are written for cycles rather than instructions: `VSQRT`, the add and
//! `VDIV` (3 instructions, 29 cycles) become 14 one-cycle ones (the kept inverse length's load
//! and store, the softening, the half, 2 Newton steps of 4, the magnitude and `l = l^2 r`),
//! each `VMLA` (3 cycles) a `VMUL` and a `VADD` (2), and the loop is unrolled by two (a taken
//! branch costs 2 to 4 cycles): 64 instructions a spring, about 96 cycles against the exact
//! loop's 49 and 116 (`firmware/mps2-an386/cycles.py` adds them up).

#![allow(unsafe_code)]

use crate::lengths::{NEWTON_STEPS, SOFTENING};
use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::spring::{Spring, LENGTH_FLOOR};

/// The node count of `mesh` when every slice is at least that long.
fn checked(mesh: &Mesh<'_>, x: &[Vec3], v: &[Vec3], force: &[Vec3]) -> bool {
    let n = mesh.node_count();
    x.len() >= n && v.len() >= n && force.len() >= n
}

// SAFETY (both wrappers): the pointers are of live slices, the forces' (and inverse lengths')
// borrowed exclusively; every spring of a `Mesh` has `i, j < mesh.node_count()` (its
// invariant: checked when the spring was added or the tables baked), and every node slice is
// at least that long (`checked`). `Spring` and `Vec3` are `repr(C)`: 2 x u16 then 3 x f32,
// and 3 x f32.

/// Adds the force of every spring of `mesh` into `force`, reading positions `x` (m) and
/// velocities `v` (m/s), as the portable loop does. Returns `false`, touching nothing, when a
/// slice is shorter than the mesh's node count.
pub(crate) fn accumulate(mesh: &Mesh<'_>, x: &[Vec3], v: &[Vec3], force: &mut [Vec3]) -> bool {
    if !checked(mesh, x, v, force) {
        return false;
    }
    let (ordinary, repulsive) = mesh.spring_runs();
    let (x, v, f) = (x.as_ptr(), v.as_ptr(), force.as_mut_ptr());
    // SAFETY: see above.
    unsafe {
        spring_loop(ordinary.as_ptr(), ordinary.len(), x, v, f);
        repulsive_loop(repulsive.as_ptr(), repulsive.len(), x, v, f);
    }
    true
}

/// [`accumulate`] with each spring's length from its kept inverse length in `inv` (one a
/// spring of the mesh), refined and kept. Returns `false`, touching nothing, when a slice is
/// too short.
pub(crate) fn accumulate_refined(
    mesh: &Mesh<'_>,
    x: &[Vec3],
    v: &[Vec3],
    force: &mut [Vec3],
    inv: &mut [f32],
) -> bool {
    if !checked(mesh, x, v, force) || inv.len() < mesh.spring_count() {
        return false;
    }
    let (ordinary, repulsive) = mesh.spring_runs();
    let (x, v, f) = (x.as_ptr(), v.as_ptr(), force.as_mut_ptr());
    let (inv_o, inv_r) = inv.split_at_mut(ordinary.len());
    // SAFETY: see above; `inv` has one element a spring of each run.
    unsafe {
        refined_loop(
            ordinary.as_ptr(),
            ordinary.len(),
            x,
            v,
            f,
            inv_o.as_mut_ptr(),
        );
        refined_repulsive_loop(
            repulsive.as_ptr(),
            repulsive.len(),
            x,
            v,
            f,
            inv_r.as_mut_ptr(),
        );
    }
    true
}

/// `$d += $n * $m` in one `VMLA.F32`: one instruction, 3 cycles on the M4.
macro_rules! vmla {
    ($d:literal, $n:literal, $m:literal, $t:literal) => {
        concat!("vmla.f32 ", $d, ", ", $n, ", ", $m, "\n")
    };
}

/// `$d += $n * $m` as `VMUL.F32` into `$t` and `VADD.F32`: the same roundings, one instruction
/// more and one cycle less on the M4.
macro_rules! vmul_vadd {
    ($d:literal, $n:literal, $m:literal, $t:literal) => {
        concat!(
            "vmul.f32 ",
            $t,
            ", ",
            $n,
            ", ",
            $m,
            "\n",
            "vadd.f32 ",
            $d,
            ", ",
            $d,
            ", ",
            $t,
            "\n",
        )
    };
}

/// The exact length: s15 = l, s0 = 1 / (l + floor), with s16 = 1.0 and s17 = the floor.
macro_rules! exact_length {
    () => {
        concat!(
            "vsqrt.f32 s15, s15\n",
            "vadd.f32 s0, s15, s17\n",
            "vdiv.f32 s0, s16, s0\n",
        )
    };
}

/// One Newton step for `r = 1 / sqrt(a)`: `r = r (1.5 - h r^2)` with h = a / 2 in s1.
macro_rules! newton {
    () => {
        concat!(
            "vmul.f32 s2, s0, s0\n",
            "vmul.f32 s2, s1, s2\n",
            "vsub.f32 s2, s16, s2\n",
            "vmul.f32 s0, s0, s2\n",
        )
    };
}

/// The refined length: s0 = r from the kept inverse length at r8 (kept back, r8 advanced),
/// s15 = l^2 r, with s16 = 1.5, s17 = the softening and s19 = 0.5.
macro_rules! refined_length {
    () => {
        concat!(
            "vldmia r8, {{s0}}\n",
            "vadd.f32 s1, s15, s17\n",
            "vmul.f32 s1, s19, s1\n",
            newton!(),
            newton!(),
            "vabs.f32 s0, s0\n",
            "vstmia r8!, {{s0}}\n",
            "vmul.f32 s15, s15, s0\n",
        )
    };
}

/// One spring. Registers: r0 the next spring, r2 the positions, r3 velocities minus positions
/// (bytes), r4 forces minus positions, r5 = 12 (bytes a `Vec3`), s18 = 0. `$madd` spells
/// `d += n m` ([`vmla`] for the fewest instructions, [`vmul_vadd`] for the fewest cycles);
/// `$length` takes the squared length in s15 to the length in s15 and the inverse length in
/// s0; `$active` goes between the scalar force (s2) and its use.
macro_rules! spring_body {
    ($madd:ident, $length:expr $(, $active:expr)*) => {
        concat!(
            "ldrh r6, [r0], #2\n",
            "ldrh r7, [r0], #2\n",
            "vldmia r0!, {{s12-s14}}\n",
            "mla r6, r6, r5, r2\n",
            "mla r7, r7, r5, r2\n",
            "vldmia r6, {{s0-s2}}\n",
            "vldmia r7, {{s3-s5}}\n",
            "add r12, r6, r3\n",
            "vldmia r12, {{s6-s8}}\n",
            "add r12, r7, r3\n",
            "vldmia r12, {{s9-s11}}\n",
            // d = x_j - x_i, w = v_j - v_i
            "vsub.f32 s3, s3, s0\n",
            "vsub.f32 s4, s4, s1\n",
            "vsub.f32 s5, s5, s2\n",
            "vsub.f32 s9, s9, s6\n",
            "vsub.f32 s10, s10, s7\n",
            "vsub.f32 s11, s11, s8\n",
            // l^2 = d . d
            "vmul.f32 s15, s3, s3\n",
            $madd!("s15", "s4", "s4", "s0"),
            $madd!("s15", "s5", "s5", "s0"),
            $length,
            // n = d / l
            "vmul.f32 s3, s3, s0\n",
            "vmul.f32 s4, s4, s0\n",
            "vmul.f32 s5, s5, s0\n",
            // f = k (l - l0) + c (w . n)
            "vmul.f32 s1, s9, s3\n",
            $madd!("s1", "s10", "s4", "s2"),
            $madd!("s1", "s11", "s5", "s2"),
            "vsub.f32 s2, s15, s12\n",
            "vmul.f32 s2, s13, s2\n",
            $madd!("s2", "s14", "s1", "s0"),
            $($active,)*
            // F = f n: added into node i, subtracted from node j
            "vmul.f32 s3, s3, s2\n",
            "vmul.f32 s4, s4, s2\n",
            "vmul.f32 s5, s5, s2\n",
            "add r6, r6, r4\n",
            "vldmia r6, {{s6-s8}}\n",
            "vadd.f32 s6, s6, s3\n",
            "vadd.f32 s7, s7, s4\n",
            "vadd.f32 s8, s8, s5\n",
            "vstmia r6, {{s6-s8}}\n",
            "add r7, r7, r4\n",
            "vldmia r7, {{s9-s11}}\n",
            "vsub.f32 s9, s9, s3\n",
            "vsub.f32 s10, s10, s4\n",
            "vsub.f32 s11, s11, s5\n",
            "vstmia r7, {{s9-s11}}\n",
        )
    };
}

/// A repulsive spring acts only while `l < l0`: otherwise the scalar force becomes 0 (`PL`
/// keeps it for `l < l0` only, NaN included, as Rust's `<` does). 4 instructions.
macro_rules! only_compressed {
    () => {
        concat!(
            "vcmp.f32 s15, s12\n",
            "vmrs APSR_nzcv, fpscr\n",
            "it pl\n",
            "vmovpl.f32 s2, s18\n",
        )
    };
}

/// Saves r4-r8 and s16-s19, reads the forces (fifth argument), sets r3, r4, r5 and s18.
macro_rules! prologue {
    () => {
        concat!(
            ".fpu fpv4-sp-d16\n",
            "push {{r4-r8, lr}}\n",
            "ldr r4, [sp, #24]\n",
            "vpush {{s16-s19}}\n",
            "subs r4, r4, r2\n",
            "subs r3, r3, r2\n",
            "movs r5, #12\n",
            "mov.w r12, #0\n",
            "vmov s18, r12\n",
        )
    };
}

/// s16 = 1.0, s17 = the length floor, for the exact length; then the count in r1 becomes the
/// end pointer, with the flags of `tst r1, #1` (odd count).
macro_rules! exact_constants {
    () => {
        concat!(
            "vmov.f32 s16, #1.0\n",
            "movw r12, #{floor_lo}\n",
            "movt r12, #{floor_hi}\n",
            "vmov s17, r12\n",
            "tst r1, #1\n",
            "add.w r1, r0, r1, lsl #4\n",
        )
    };
}

/// r8 = the inverse lengths (sixth argument, past the 24 + 16 bytes saved), s16 = 1.5,
/// s17 = the softening, s19 = 0.5, for the refined length; then the end pointer and flags as
/// for the exact length.
macro_rules! refined_constants {
    () => {
        concat!(
            "ldr r8, [sp, #44]\n",
            "vmov.f32 s16, #1.5\n",
            "vmov.f32 s19, #0.5\n",
            "movw r12, #{soft_lo}\n",
            "movt r12, #{soft_hi}\n",
            "vmov s17, r12\n",
            "tst r1, #1\n",
            "add.w r1, r0, r1, lsl #4\n",
        )
    };
}

/// The loop over the springs from r0 to r1, unrolled by two: an odd count starts at the second
/// copy.
macro_rules! unrolled {
    ($body:expr) => {
        concat!(
            "bne 2f\n",
            "cmp r0, r1\n",
            "beq 3f\n",
            "1:\n",
            $body,
            "2:\n",
            $body,
            "cmp r0, r1\n",
            "bne 1b\n",
            "3:\n",
            "vpop {{s16-s19}}\n",
            "pop {{r4-r8, pc}}\n",
        )
    };
}

/// The loop over the springs from r0 to r1, not unrolled (the flags of `tst` unused).
macro_rules! rolled {
    ($body:expr) => {
        concat!(
            "cmp r0, r1\n",
            "beq 3f\n",
            "1:\n",
            $body,
            "cmp r0, r1\n",
            "bne 1b\n",
            "3:\n",
            "vpop {{s16-s19}}\n",
            "pop {{r4-r8, pc}}\n",
        )
    };
}

/// `count` springs from `springs`, positions `x`, velocities `v`, forces `f` (one `Vec3` a
/// node.
///
/// # Safety
/// Every spring's `i` and `j` index all three node arrays, and `f` is not aliased.
#[unsafe(naked)]
unsafe extern "C" fn spring_loop(
    springs: *const Spring,
    count: usize,
    x: *const Vec3,
    v: *const Vec3,
    f: *mut Vec3,
) {
    // SAFETY: AAPCS: the arguments in r0..r3 and on the stack; r4-r8 and s16-s19 are saved
    // and restored, everything else written is caller-saved. No memory but the caller's
    // arrays.
    core::arch::naked_asm!(
        prologue!(),
        exact_constants!(),
        rolled!(spring_body!(vmla, exact_length!())),
        floor_lo = const LENGTH_FLOOR.to_bits() & 0xffff,
        floor_hi = const LENGTH_FLOOR.to_bits() >> 16,
    )
}

/// As [`spring_loop`] for repulsive springs (4 instructions more a spring), not unrolled.
///
/// # Safety
/// As [`spring_loop`].
#[unsafe(naked)]
unsafe extern "C" fn repulsive_loop(
    springs: *const Spring,
    count: usize,
    x: *const Vec3,
    v: *const Vec3,
    f: *mut Vec3,
) {
    // SAFETY: as `spring_loop`.
    core::arch::naked_asm!(
        prologue!(),
        exact_constants!(),
        rolled!(spring_body!(vmla, exact_length!(), only_compressed!())),
        floor_lo = const LENGTH_FLOOR.to_bits() & 0xffff,
        floor_hi = const LENGTH_FLOOR.to_bits() >> 16,
    )
}

/// As [`spring_loop`] with the lengths refined from `inv`, one a spring, kept back.
///
/// # Safety
/// As [`spring_loop`], and `inv` holds `count` elements, not aliased.
#[unsafe(naked)]
unsafe extern "C" fn refined_loop(
    springs: *const Spring,
    count: usize,
    x: *const Vec3,
    v: *const Vec3,
    f: *mut Vec3,
    inv: *mut f32,
) {
    // SAFETY: as `spring_loop`.
    core::arch::naked_asm!(
        prologue!(),
        refined_constants!(),
        unrolled!(spring_body!(vmul_vadd, refined_length!())),
        soft_lo = const SOFTENING.to_bits() & 0xffff,
        soft_hi = const SOFTENING.to_bits() >> 16,
    )
}

/// As [`refined_loop`] for repulsive springs, not unrolled.
///
/// # Safety
/// As [`refined_loop`].
#[unsafe(naked)]
unsafe extern "C" fn refined_repulsive_loop(
    springs: *const Spring,
    count: usize,
    x: *const Vec3,
    v: *const Vec3,
    f: *mut Vec3,
    inv: *mut f32,
) {
    // SAFETY: as `spring_loop`.
    core::arch::naked_asm!(
        prologue!(),
        refined_constants!(),
        rolled!(spring_body!(vmul_vadd, refined_length!(), only_compressed!())),
        soft_lo = const SOFTENING.to_bits() & 0xffff,
        soft_hi = const SOFTENING.to_bits() >> 16,
    )
}

const _: () = assert!(
    NEWTON_STEPS == 2,
    "refined_length! spells out two Newton steps"
);
