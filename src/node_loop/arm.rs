//! The node loops in Thumb-2 assembly for hard-float Cortex-M: the arithmetic of
//! [`portable`](super::portable) in the same order (`VMLA.F32` rounds its product before the
//! add, so `x + v b` is two roundings as in Rust), with each `Vec3` moved by one `VLDM` or
//! `VSTM`. The divergence sum is kept in two accumulators (positions, velocities), so its
//! value differs from the portable loop's in rounding; only its finiteness is used.

#![allow(unsafe_code)]

use crate::math::Vec3;

// SAFETY (all four wrappers): the slices are live and of one length `n` (the callers in
// `super` cut them to the shortest), the mutable ones borrowed exclusively; the assembly reads
// and writes `n` elements of each from its start and nothing else. `Vec3` is `repr(C)`.

pub(super) fn weights(f: &mut [Vec3], m: &[f32], g: Vec3) {
    // SAFETY: see above.
    unsafe { weights_loop(f.as_mut_ptr(), m.as_ptr(), f.len(), g.x, g.y, g.z) }
}

pub(super) fn update<const KICK_FIRST: bool, const FEWEST_CYCLES: bool>(
    x: &mut [Vec3],
    v: &mut [Vec3],
    f: &[Vec3],
    w: &[f32],
    a: f32,
    b: f32,
) -> f32 {
    let update = match (KICK_FIRST, FEWEST_CYCLES) {
        (true, false) => kick_drift_loop,
        (true, true) => kick_drift_cycles_loop,
        (false, _) => drift_kick_loop,
    };
    // SAFETY: see above.
    unsafe {
        update(
            x.as_mut_ptr(),
            v.as_mut_ptr(),
            f.as_ptr(),
            w.as_ptr(),
            x.len(),
            a,
            b,
        )
    }
}

pub(super) fn drift_weights(
    x: &mut [Vec3],
    v: &[Vec3],
    f: &mut [Vec3],
    m: &[f32],
    h: f32,
    g: Vec3,
) {
    // SAFETY: see above.
    unsafe {
        drift_weights_loop(
            x.as_mut_ptr(),
            v.as_ptr(),
            f.as_mut_ptr(),
            m.as_ptr(),
            x.len(),
            h,
            g.x,
            g.y,
            g.z,
        )
    }
}

pub(super) fn scale(out: &mut [Vec3], d: &[Vec3], s: f32) {
    // SAFETY: see above.
    unsafe { scale_loop(out.as_mut_ptr(), d.as_ptr(), out.len(), s) }
}

pub(super) fn stormer(
    x: &mut [Vec3],
    v: &mut [Vec3],
    f: &[Vec3],
    w: &[f32],
    d: &mut [Vec3],
    dt: f32,
) -> f32 {
    // SAFETY: see above.
    unsafe {
        stormer_loop(
            x.as_mut_ptr(),
            v.as_mut_ptr(),
            f.as_ptr(),
            w.as_ptr(),
            d.as_mut_ptr(),
            x.len(),
            dt * dt,
            1.0 / dt,
            0.5 * dt,
        )
    }
}

pub(super) fn step_back(d: &mut [Vec3], v: &[Vec3], f: &[Vec3], w: &[f32], dt: f32) {
    // SAFETY: see above.
    unsafe {
        step_back_loop(
            d.as_mut_ptr(),
            v.as_ptr(),
            f.as_ptr(),
            w.as_ptr(),
            d.len(),
            dt,
            -0.5 * (dt * dt),
        )
    }
}

/// `d = (v dt) + (f w) back` for `n` nodes: Stormer Verlet's first displacement. 14
/// instructions a node.
///
/// # Safety
/// `d`, `v`, `f`, `w` point to `n` elements each, `d` not aliased.
#[unsafe(naked)]
unsafe extern "C" fn step_back_loop(
    d: *mut Vec3,
    v: *const Vec3,
    f: *const Vec3,
    w: *const f32,
    n: usize,
    dt: f32,
    back: f32,
) {
    // SAFETY: AAPCS-VFP: pointers in r0-r3, `n` on the stack, `dt` and `back` in s0, s1; r4
    // is saved, everything else written is caller-saved.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "push {{r4, lr}}",
        "ldr r4, [sp, #8]",
        "cbz r4, 2f",
        "1:",
        "vldmia r3!, {{s2}}",
        "vldmia r1!, {{s3-s5}}",
        "vldmia r2!, {{s6-s8}}",
        "vmul.f32 s3, s3, s0",
        "vmul.f32 s4, s4, s0",
        "vmul.f32 s5, s5, s0",
        "vmul.f32 s6, s6, s2",
        "vmul.f32 s7, s7, s2",
        "vmul.f32 s8, s8, s2",
        "vmla.f32 s3, s6, s1",
        "vmla.f32 s4, s7, s1",
        "vmla.f32 s5, s8, s1",
        "vstmia r0!, {{s3-s5}}",
        "subs r4, r4, #1",
        "bne 1b",
        "2:",
        "pop {{r4, pc}}",
    )
}

/// `out[i] = d[i] s` for `n` nodes: 7 instructions a node.
///
/// # Safety
/// `out` and `d` point to `n` elements each, `out` not aliased.
#[unsafe(naked)]
unsafe extern "C" fn scale_loop(out: *mut Vec3, d: *const Vec3, n: usize, s: f32) {
    // SAFETY: AAPCS-VFP: pointers and count in r0-r2, `s` in s0; only caller-saved
    // registers are written.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "cbz r2, 2f",
        "1:",
        "vldmia r1!, {{s1-s3}}",
        "vmul.f32 s1, s1, s0",
        "vmul.f32 s2, s2, s0",
        "vmul.f32 s3, s3, s0",
        "vstmia r0!, {{s1-s3}}",
        "subs r2, r2, #1",
        "bne 1b",
        "2:",
        "bx lr",
    )
}

/// Stormer Verlet's update of `n` nodes from the last displacements `d`: `a = f w`,
/// `d += a dt^2`, `x += d`, `v = d / dt + a dt / 2`; returns the sum of squares. 30
/// instructions a node.
///
/// # Safety
/// `x`, `v`, `f`, `w`, `d` point to `n` elements each, `x`, `v` and `d` not aliased.
#[unsafe(naked)]
#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn stormer_loop(
    x: *mut Vec3,
    v: *mut Vec3,
    f: *const Vec3,
    w: *const f32,
    d: *mut Vec3,
    n: usize,
    dt2: f32,
    inv_dt: f32,
    half_dt: f32,
) -> f32 {
    // SAFETY: AAPCS-VFP: pointers in r0-r3, `d` and `n` on the stack, the scalars in s0-s2,
    // the result in s0; r4-r6 are saved, everything else written is caller-saved.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "push {{r4-r6, lr}}",
        "ldr r4, [sp, #16]",
        "ldr r5, [sp, #20]",
        "mov.w r12, #0",
        "vmov s3, r12",
        "vmov s4, r12",
        "cbz r5, 2f",
        "1:",
        "vldmia r3!, {{s14}}",
        "vldmia r2!, {{s5-s7}}",
        "vldmia r4, {{s8-s10}}",
        "vldmia r0, {{s11-s13}}",
        "vmul.f32 s5, s5, s14",
        "vmul.f32 s6, s6, s14",
        "vmul.f32 s7, s7, s14",
        "vmla.f32 s8, s5, s0",
        "vmla.f32 s9, s6, s0",
        "vmla.f32 s10, s7, s0",
        "vadd.f32 s11, s11, s8",
        "vadd.f32 s12, s12, s9",
        "vadd.f32 s13, s13, s10",
        "vstmia r4!, {{s8-s10}}",
        "vstmia r0!, {{s11-s13}}",
        "vmla.f32 s3, s11, s11",
        "vmla.f32 s3, s12, s12",
        "vmla.f32 s3, s13, s13",
        "vmul.f32 s11, s8, s1",
        "vmul.f32 s12, s9, s1",
        "vmul.f32 s13, s10, s1",
        "vmla.f32 s11, s5, s2",
        "vmla.f32 s12, s6, s2",
        "vmla.f32 s13, s7, s2",
        "vstmia r1!, {{s11-s13}}",
        "vmla.f32 s4, s11, s11",
        "vmla.f32 s4, s12, s12",
        "vmla.f32 s4, s13, s13",
        "subs r5, r5, #1",
        "bne 1b",
        "2:",
        "vadd.f32 s0, s3, s4",
        "pop {{r4-r6, pc}}",
    )
}

/// `f[i] = g m[i]` for `n` nodes: 7 instructions a node.
///
/// # Safety
/// `f` and `m` point to `n` elements each, `f` not aliased.
#[unsafe(naked)]
unsafe extern "C" fn weights_loop(
    f: *mut Vec3,
    m: *const f32,
    n: usize,
    gx: f32,
    gy: f32,
    gz: f32,
) {
    // SAFETY: AAPCS-VFP: pointers and count in r0-r2, g in s0-s2; only caller-saved
    // registers are written.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "cbz r2, 2f",
        "1:",
        "vldmia r1!, {{s3}}",
        "vmul.f32 s4, s0, s3",
        "vmul.f32 s5, s1, s3",
        "vmul.f32 s6, s2, s3",
        "vstmia r0!, {{s4-s6}}",
        "subs r2, r2, #1",
        "bne 1b",
        "2:",
        "bx lr",
    )
}

/// The squares of the new position (s5-s7) and velocity (s8-s10) into the sums s2 and s3.
macro_rules! squares {
    () => {
        concat!(
            "vmla.f32 s2, s5, s5\n",
            "vmla.f32 s2, s6, s6\n",
            "vmla.f32 s2, s7, s7\n",
            "vmla.f32 s3, s8, s8\n",
            "vmla.f32 s3, s9, s9\n",
            "vmla.f32 s3, s10, s10\n",
        )
    };
}

/// Loads node `x` (s5-s7), `v` (s8-s10), `f` (s11-s13) and `w` (s14), the forces and inverse
/// masses advancing; the sums s2, s3 start at 0 and the count is read into r4.
macro_rules! node_loop_entry {
    () => {
        concat!(
            ".fpu fpv4-sp-d16\n",
            "push {{r4, lr}}\n",
            "ldr r4, [sp, #8]\n",
            "mov.w r12, #0\n",
            "vmov s2, r12\n",
            "vmov s3, r12\n",
            "cbz r4, 2f\n",
            "1:\n",
            "vldmia r3!, {{s14}}\n",
            "vldmia r0, {{s5-s7}}\n",
            "vldmia r1, {{s8-s10}}\n",
            "vldmia r2!, {{s11-s13}}\n",
        )
    };
}

/// The kick `v += f (w a)`: s4 = w a, then `VMUL` and `VADD` per component (a `VMLA` would
/// be one instruction less and one cycle more on the M4), s15 the product.
macro_rules! kick {
    () => {
        concat!(
            "vmul.f32 s4, s14, s0\n",
            "vmul.f32 s15, s11, s4\n",
            "vadd.f32 s8, s8, s15\n",
            "vmul.f32 s15, s12, s4\n",
            "vadd.f32 s9, s9, s15\n",
            "vmul.f32 s15, s13, s4\n",
            "vadd.f32 s10, s10, s15\n",
        )
    };
}

/// The drift `x += v b`, as the kick.
macro_rules! drift {
    () => {
        concat!(
            "vmul.f32 s15, s8, s1\n",
            "vadd.f32 s5, s5, s15\n",
            "vmul.f32 s15, s9, s1\n",
            "vadd.f32 s6, s6, s15\n",
            "vmul.f32 s15, s10, s1\n",
            "vadd.f32 s7, s7, s15\n",
        )
    };
}

/// The squares as `VMUL` into s4 (free after the kick) and `VADD`: one cycle fewer each.
macro_rules! squares_in_cycles {
    () => {
        concat!(
            "vmul.f32 s4, s5, s5\n",
            "vadd.f32 s2, s2, s4\n",
            "vmul.f32 s4, s6, s6\n",
            "vadd.f32 s2, s2, s4\n",
            "vmul.f32 s4, s7, s7\n",
            "vadd.f32 s2, s2, s4\n",
            "vmul.f32 s4, s8, s8\n",
            "vadd.f32 s3, s3, s4\n",
            "vmul.f32 s4, s9, s9\n",
            "vadd.f32 s3, s3, s4\n",
            "vmul.f32 s4, s10, s10\n",
            "vadd.f32 s3, s3, s4\n",
        )
    };
}

/// Stores the node, adds its squares (`$squares`) and loops; returns the sum in s0.
macro_rules! node_loop_exit {
    ($squares:expr) => {
        concat!(
            "vstmia r1!, {{s8-s10}}\n",
            "vstmia r0!, {{s5-s7}}\n",
            $squares,
            "subs r4, r4, #1\n",
            "bne 1b\n",
            "2:\n",
            "vadd.f32 s0, s2, s3\n",
            "pop {{r4, pc}}\n",
        )
    };
}

/// `v += f (w a)`, then `x += v b`, for `n` nodes; returns the sum of squares. 27
/// instructions a node.
///
/// # Safety
/// `x`, `v`, `f`, `w` point to `n` elements each, `x` and `v` not aliased.
#[unsafe(naked)]
unsafe extern "C" fn kick_drift_loop(
    x: *mut Vec3,
    v: *mut Vec3,
    f: *const Vec3,
    w: *const f32,
    n: usize,
    a: f32,
    b: f32,
) -> f32 {
    // SAFETY: AAPCS-VFP: pointers in r0-r3, `n` on the stack, `a` and `b` in s0, s1, the
    // result in s0; r4 is saved, everything else written is caller-saved.
    core::arch::naked_asm!(
        node_loop_entry!(),
        kick!(),
        drift!(),
        node_loop_exit!(squares!()),
    )
}

/// [`kick_drift_loop`] with the squares written for cycles: 33 instructions a node, 6 cycles
/// fewer.
///
/// # Safety
/// As [`kick_drift_loop`].
#[unsafe(naked)]
unsafe extern "C" fn kick_drift_cycles_loop(
    x: *mut Vec3,
    v: *mut Vec3,
    f: *const Vec3,
    w: *const f32,
    n: usize,
    a: f32,
    b: f32,
) -> f32 {
    // SAFETY: as `kick_drift_loop`.
    core::arch::naked_asm!(
        node_loop_entry!(),
        kick!(),
        drift!(),
        node_loop_exit!(squares_in_cycles!()),
    )
}

/// `x += v b` with the old velocity, then `v += f (w a)`, for `n` nodes; returns the sum of
/// squares. 27 instructions a node.
///
/// # Safety
/// As [`kick_drift_loop`].
#[unsafe(naked)]
unsafe extern "C" fn drift_kick_loop(
    x: *mut Vec3,
    v: *mut Vec3,
    f: *const Vec3,
    w: *const f32,
    n: usize,
    a: f32,
    b: f32,
) -> f32 {
    // SAFETY: as `kick_drift_loop`.
    core::arch::naked_asm!(
        node_loop_entry!(),
        drift!(),
        kick!(),
        node_loop_exit!(squares!()),
    )
}

/// `x += v h` and `f = g m` for `n` nodes: 13 instructions a node.
///
/// # Safety
/// `x`, `v`, `f`, `m` point to `n` elements each, `x` and `f` not aliased.
#[unsafe(naked)]
#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn drift_weights_loop(
    x: *mut Vec3,
    v: *const Vec3,
    f: *mut Vec3,
    m: *const f32,
    n: usize,
    h: f32,
    gx: f32,
    gy: f32,
    gz: f32,
) {
    // SAFETY: AAPCS-VFP: pointers in r0-r3, `n` on the stack, `h` and `g` in s0-s3; r4 is
    // saved, everything else written is caller-saved.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "push {{r4, lr}}",
        "ldr r4, [sp, #8]",
        "cbz r4, 2f",
        "1:",
        "vldmia r3!, {{s4}}",
        "vldmia r0, {{s5-s7}}",
        "vldmia r1!, {{s8-s10}}",
        "vmla.f32 s5, s8, s0",
        "vmla.f32 s6, s9, s0",
        "vmla.f32 s7, s10, s0",
        "vstmia r0!, {{s5-s7}}",
        "vmul.f32 s8, s1, s4",
        "vmul.f32 s9, s2, s4",
        "vmul.f32 s10, s3, s4",
        "vstmia r2!, {{s8-s10}}",
        "subs r4, r4, #1",
        "bne 1b",
        "2:",
        "pop {{r4, pc}}",
    )
}
