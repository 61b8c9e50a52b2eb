//! The ordinary spring loop in Thumb-2 assembly for hard-float Cortex-M (ARMv7E-M and up).
//!
//! The same operations as [`Spring::force`](crate::spring::Spring::force), in the same order
//! and with the same roundings, so the result is bit for bit the portable loop's (the golden
//! hashes, computed on the host and under QEMU, show it). `VMLA.F32` rounds its product before
//! the add (ARMv7-M ARM, A7.7.50), so `a + b * c` stays two roundings as in Rust.
//!
//! Why assembly: stable Rust exposes no FPU target feature on these targets, so `VSQRT.F32` is
//! reachable only through a call, which makes LLVM spill the loop's live values around it; and
//! the portable loop's index checks and address arithmetic cost another 20 instructions a spring.
//! Here a spring is 47 instructions (two loops unrolled: 48 with the loop's own):
//! 2 loads of the indices, 1 of rest length, stiffness and damping (`VLDM`), 2 `MLA` for the
//! node addresses, 2 adds for the velocities, 4 `VLDM` of positions and velocities, 6
//! subtractions, 3 for the squared length, `VSQRT`, the length floor's add, `VDIV`, 3 for the
//! unit vector, 3 for the damper's `w . n`, 3 for the scalar force, 3 for the force vector, and 2 x
//! 6 to add it into both nodes (`VLDM`, 3 adds, `VSTM` and the address).

use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::spring::{Spring, LENGTH_FLOOR};

/// Adds the force of every spring of `mesh` into `force`, reading positions `x` (m) and
/// velocities `v` (m/s), as the portable loop does. Returns `false`, touching nothing, when a
/// slice is shorter than the mesh's node count.
#[allow(unsafe_code)]
pub(crate) fn accumulate(mesh: &Mesh<'_>, x: &[Vec3], v: &[Vec3], force: &mut [Vec3]) -> bool {
    let n = mesh.node_count();
    if x.len() < n || v.len() < n || force.len() < n {
        return false;
    }
    let (ordinary, repulsive) = mesh.spring_runs();
    // SAFETY: the pointers are of live slices, the forces' borrowed exclusively; every spring
    // of a `Mesh` has `i, j < mesh.node_count()` (its invariant: checked when the spring was
    // added or the tables baked), and every slice is at least that long (checked above).
    // `Spring` and `Vec3` are `repr(C)`: 2 x u16 then 3 x f32, and 3 x f32.
    unsafe {
        spring_loop(
            ordinary.as_ptr(),
            ordinary.len(),
            x.as_ptr(),
            v.as_ptr(),
            force.as_mut_ptr(),
        );
        repulsive_loop(
            repulsive.as_ptr(),
            repulsive.len(),
            x.as_ptr(),
            v.as_ptr(),
            force.as_mut_ptr(),
        );
    }
    true
}

/// One spring (its body is spelt out twice to unroll the loop by two: a taken branch costs 2
/// to 4 cycles on the M4). Registers: r0 the next spring, r2 the positions, r3 velocities minus
/// positions (bytes), r4 forces minus positions, r5 = 12 (bytes a `Vec3`); s16 = 1.0,
/// s17 = the length floor, s18 = 0. `$active` goes between the scalar force (s2) and its use.
macro_rules! spring_body {
    ($($active:literal)*) => {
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
            // l = sqrt(d . d); 1 / (l + floor)
            "vmul.f32 s15, s3, s3\n",
            "vmla.f32 s15, s4, s4\n",
            "vmla.f32 s15, s5, s5\n",
            "vsqrt.f32 s15, s15\n",
            "vadd.f32 s0, s15, s17\n",
            "vdiv.f32 s0, s16, s0\n",
            // n = d / l
            "vmul.f32 s3, s3, s0\n",
            "vmul.f32 s4, s4, s0\n",
            "vmul.f32 s5, s5, s0\n",
            // f = k (l - l0) + c (w . n)
            "vmul.f32 s1, s9, s3\n",
            "vmla.f32 s1, s10, s4\n",
            "vmla.f32 s1, s11, s5\n",
            "vsub.f32 s2, s15, s12\n",
            "vmul.f32 s2, s13, s2\n",
            "vmla.f32 s2, s14, s1\n",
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

/// Saves registers, loads the constants and turns the count in r1 into the end pointer, with
/// the flags set by `tst r1, #1` (odd count) just before.
macro_rules! prologue {
    () => {
        concat!(
            ".fpu fpv4-sp-d16\n",
            "push {{r4-r7, lr}}\n",
            "ldr r4, [sp, #20]\n",
            "vpush {{s16-s18}}\n",
            "subs r4, r4, r2\n",
            "subs r3, r3, r2\n",
            "movs r5, #12\n",
            "vmov.f32 s16, #1.0\n",
            "movw r12, #{floor_lo}\n",
            "movt r12, #{floor_hi}\n",
            "vmov s17, r12\n",
            "mov.w r12, #0\n",
            "vmov s18, r12\n",
            "tst r1, #1\n",
            "add.w r1, r0, r1, lsl #4\n",
        )
    };
}

/// Restores the registers and returns.
macro_rules! epilogue {
    () => {
        concat!("vpop {{s16-s18}}\n", "pop {{r4-r7, pc}}\n")
    };
}

/// `count` springs from `springs`; positions `x`, velocities `v`, forces `f`, one `Vec3` a node.
///
/// # Safety
/// Every spring's `i` and `j` index all three node arrays, and `f` is not aliased.
#[allow(unsafe_code)]
#[unsafe(naked)]
unsafe extern "C" fn spring_loop(
    springs: *const Spring,
    count: usize,
    x: *const Vec3,
    v: *const Vec3,
    f: *mut Vec3,
) {
    // SAFETY: AAPCS: the arguments in r0..r3 and on the stack; r4-r7 and s16-s17 are saved and
    // restored, everything else used is caller-saved. No memory but the caller's arrays.
    core::arch::naked_asm!(
        prologue!(),
        // An odd count starts at the second copy.
        "bne 2f",
        "cmp r0, r1",
        "beq 3f",
        "1:",
        spring_body!(),
        "2:",
        spring_body!(),
        "cmp r0, r1",
        "bne 1b",
        "3:",
        epilogue!(),
        floor_lo = const LENGTH_FLOOR.to_bits() & 0xffff,
        floor_hi = const LENGTH_FLOOR.to_bits() >> 16,
    )
}

/// As [`spring_loop`] for repulsive springs, which act only while `l < l0`: 4 instructions
/// more a spring (`VCMP`, `VMRS`, `IT`, a conditional move of 0 into the scalar force; `PL`
/// keeps it for `l < l0` only, NaN included, as Rust's `<` does), not unrolled.
///
/// # Safety
/// As [`spring_loop`].
#[allow(unsafe_code)]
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
        "cmp r0, r1",
        "beq 3f",
        "1:",
        spring_body!(
            "vcmp.f32 s15, s12\n"
            "vmrs APSR_nzcv, fpscr\n"
            "it pl\n"
            "vmovpl.f32 s2, s18\n"
        ),
        "cmp r0, r1",
        "bne 1b",
        "3:",
        epilogue!(),
        floor_lo = const LENGTH_FLOOR.to_bits() & 0xffff,
        floor_hi = const LENGTH_FLOOR.to_bits() >> 16,
    )
}
