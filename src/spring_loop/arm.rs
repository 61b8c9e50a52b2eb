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

/// Adds the force of every ordinary spring of `mesh` into `force`, reading positions `x` (m)
/// and velocities `v` (m/s), as the portable loop does with `REPULSIVE = false`. Returns
/// `false`, touching nothing, when a slice is shorter than the mesh's node count.
#[allow(unsafe_code)]
pub(crate) fn accumulate(mesh: &Mesh<'_>, x: &[Vec3], v: &[Vec3], force: &mut [Vec3]) -> bool {
    let n = mesh.node_count();
    if x.len() < n || v.len() < n || force.len() < n {
        return false;
    }
    let springs = mesh.spring_runs().0;
    // SAFETY: the pointers are of live slices, the forces' borrowed exclusively; every spring
    // of a `Mesh` has `i, j < mesh.node_count()` (its invariant: checked when the spring was
    // added or the tables baked), and every slice is at least that long (checked above).
    // `Spring` and `Vec3` are `repr(C)`: 2 x u16 then 3 x f32, and 3 x f32.
    unsafe {
        spring_loop(
            springs.as_ptr(),
            springs.len(),
            x.as_ptr(),
            v.as_ptr(),
            force.as_mut_ptr(),
        )
    }
    true
}

/// One spring (its body is spelt out twice to unroll the loop by two: a taken branch costs 2
/// to 4 cycles on the M4). Registers: r0 the next spring, r2 the positions, r3 velocities minus
/// positions (bytes), r4 forces minus positions, r5 = 12 (bytes a `Vec3`); s16 = 1.0,
/// s17 = the length floor.
macro_rules! spring_body {
    () => {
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
        ".fpu fpv4-sp-d16",
        "push {{r4-r7, lr}}",
        "ldr r4, [sp, #20]",
        "vpush {{s16-s17}}",
        "subs r4, r4, r2",
        "subs r3, r3, r2",
        "movs r5, #12",
        "vmov.f32 s16, #1.0",
        "movw r12, #{floor_lo}",
        "movt r12, #{floor_hi}",
        "vmov s17, r12",
        // r1 = the end of the springs; an odd count starts at the second copy.
        "tst r1, #1",
        "add.w r1, r0, r1, lsl #4",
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
        "vpop {{s16-s17}}",
        "pop {{r4-r7, pc}}",
        floor_lo = const LENGTH_FLOOR.to_bits() & 0xffff,
        floor_hi = const LENGTH_FLOOR.to_bits() >> 16,
    )
}
