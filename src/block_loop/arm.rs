//! The block loops in Thumb-2 assembly for hard-float Cortex-M (ARMv7E-M and up).
//!
//! The same operations as the portable loop, in the same order and with the same roundings,
//! so the products are bit for bit its (the stiff scenario's golden hashes, computed on the
//! host and under QEMU, show it). Written for cycles, as the refined spring loop is: each
//! `d += n m` a `VMUL.F32` and a `VADD.F32` (2 cycles on the M4, where `VMLA.F32` takes 3).
//! An edge is 51 instructions: 2 loads of the indices, 2 `MLA` for the nodes' addresses, a
//! `VLDM` of the block and 2 of the nodes' `p`, then for each node 15 for its 3 rows, an add
//! for its `q`'s address, a `VLDM`, 3 adds and a `VSTM`, and the loop's 2. A node is 24: 3
//! `VLDM`, 15 for the rows, 3 adds, a `VSTM` and the loop's 2.
//!
//! A tetrahedron's blocks are one call, unrolled over its corners and edges: 237 instructions
//! where the compiler's took 534. A node block's diagonal gets `w w` where the portable loop
//! adds `w w + 0`, the same bits: a square is never `-0`.

#![allow(unsafe_code)]

use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::spring::Spring;

/// `q += A p` as the portable loop. Returns `false`, touching nothing, when `p` or `q` is
/// shorter than the mesh's node count.
pub(super) fn add_product(
    mesh: &Mesh<'_>,
    (nodes, edges): (&[[f32; 6]], &[[f32; 9]]),
    p: &[Vec3],
    q: &mut [Vec3],
) -> bool {
    let n = mesh.node_count();
    if p.len() < n || q.len() < n {
        return false;
    }
    let count = q.len().min(p.len()).min(nodes.len());
    let springs = mesh.springs();
    let edge_count = springs.len().min(edges.len());
    // SAFETY: the pointers are of live slices, `q`'s borrowed exclusively; `count` nodes of
    // each exist, and `edge_count` springs and edges; every spring of a `Mesh` has
    // `i, j < mesh.node_count()` (its invariant: checked when the spring was added or the
    // tables baked), and `p` and `q` are at least that long. `Spring` and `Vec3` are
    // `repr(C)`: 2 x u16 then 3 x f32, and 3 x f32; the blocks are arrays of f32.
    unsafe {
        node_loop(nodes.as_ptr().cast(), count, p.as_ptr(), q.as_mut_ptr());
        edge_loop(
            springs.as_ptr(),
            edge_count,
            p.as_ptr(),
            q.as_mut_ptr(),
            edges.as_ptr().cast(),
        );
    }
    true
}

/// `d = n m`, then `d += n m` twice, as `VMUL.F32`s into `$d` and s15 and `VADD.F32`s: one row
/// `(a x + b y) + c z`.
macro_rules! row {
    ($d:literal, $a:literal, $x:literal, $b:literal, $y:literal, $c:literal, $z:literal) => {
        concat!(
            "vmul.f32 ",
            $d,
            ", ",
            $a,
            ", ",
            $x,
            "\n",
            "vmul.f32 s15, ",
            $b,
            ", ",
            $y,
            "\n",
            "vadd.f32 ",
            $d,
            ", ",
            $d,
            ", s15\n",
            "vmul.f32 s15, ",
            $c,
            ", ",
            $z,
            "\n",
            "vadd.f32 ",
            $d,
            ", ",
            $d,
            ", s15\n",
        )
    };
}

/// `q[i] += (s16, s17, s18)`, `q[i]` at `$p + r3` with `$p` the address of `p[i]`.
macro_rules! into_q {
    ($p:literal) => {
        concat!(
            "add r12, ",
            $p,
            ", r3\n",
            "vldmia r12, {{s12-s14}}\n",
            "vadd.f32 s12, s12, s16\n",
            "vadd.f32 s13, s13, s17\n",
            "vadd.f32 s14, s14, s18\n",
            "vstmia r12, {{s12-s14}}\n",
        )
    };
}

/// `count` node blocks (6 x f32 each) from `blocks`: `q[i] += B_i p[i]`.
///
/// # Safety
/// `blocks`, `p` and `q` hold `count` items each, and `q` is not aliased.
#[unsafe(naked)]
unsafe extern "C" fn node_loop(blocks: *const f32, count: usize, p: *const Vec3, q: *mut Vec3) {
    // SAFETY: AAPCS: the arguments in r0..r3; only r0..r3 and s0..s15 are written, all
    // caller-saved. No memory but the caller's arrays.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "cmp r1, #0",
        "beq 2f",
        "1:",
        // s0..s5 = xx yy zz xy xz yz, s6..s8 = p, s9..s11 = q
        "vldmia r0!, {{s0-s5}}",
        "vldmia r2!, {{s6-s8}}",
        "vldmia r3, {{s9-s11}}",
        row!("s12", "s0", "s6", "s3", "s7", "s4", "s8"),
        row!("s13", "s3", "s6", "s1", "s7", "s5", "s8"),
        row!("s14", "s4", "s6", "s5", "s7", "s2", "s8"),
        "vadd.f32 s9, s9, s12",
        "vadd.f32 s10, s10, s13",
        "vadd.f32 s11, s11, s14",
        "vstmia r3!, {{s9-s11}}",
        "subs r1, r1, #1",
        "bne 1b",
        "2:",
        "bx lr",
    )
}

/// `count` edges: spring `k = (i, j)` of `springs` with block `E_k` (9 x f32, row-major) of
/// `blocks`: `q[i] += E_k p[j]`, then `q[j] += E_k^T p[i]`.
///
/// # Safety
/// `springs` and `blocks` hold `count` items, every spring's `i` and `j` index `p` and `q`,
/// and `q` is not aliased.
#[unsafe(naked)]
unsafe extern "C" fn edge_loop(
    springs: *const Spring,
    count: usize,
    p: *const Vec3,
    q: *mut Vec3,
    blocks: *const f32,
) {
    // SAFETY: AAPCS: the arguments in r0..r3 and on the stack; r4-r7 and s16-s18 are saved
    // and restored, everything else written is caller-saved. No memory but the caller's
    // arrays.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "push {{r4-r7}}",
        "ldr r4, [sp, #16]",
        "vpush {{s16-s18}}",
        // r1 the springs' end, r3 = q - p (bytes), r5 = 12 (bytes a `Vec3`)
        "add.w r1, r0, r1, lsl #4",
        "subs r3, r3, r2",
        "movs r5, #12",
        "cmp r0, r1",
        "beq 2f",
        "1:",
        "ldrh r7, [r0, #2]",
        "ldrh r6, [r0], #16",
        // s0..s8 = a b c d f g k l m
        "vldmia r4!, {{s0-s8}}",
        "mla r6, r6, r5, r2",
        "mla r7, r7, r5, r2",
        // s9..s11 = p[i], s12..s14 = p[j]
        "vldmia r6, {{s9-s11}}",
        "vldmia r7, {{s12-s14}}",
        row!("s16", "s0", "s12", "s1", "s13", "s2", "s14"),
        row!("s17", "s3", "s12", "s4", "s13", "s5", "s14"),
        row!("s18", "s6", "s12", "s7", "s13", "s8", "s14"),
        into_q!("r6"),
        row!("s16", "s0", "s9", "s3", "s10", "s6", "s11"),
        row!("s17", "s1", "s9", "s4", "s10", "s7", "s11"),
        row!("s18", "s2", "s9", "s5", "s10", "s8", "s11"),
        into_q!("r7"),
        "cmp r0, r1",
        "bne 1b",
        "2:",
        "vpop {{s16-s18}}",
        "pop {{r4-r7}}",
        "bx lr",
    )
}

/// Corner `i` (the next of r1, advanced) with gradient `(x, y, z)`: its node block at
/// `r3 + 24 i` gets `w w^T`, in s12..s18.
macro_rules! corner {
    ($x:literal, $y:literal, $z:literal) => {
        concat!(
            "ldrh r5, [r1], #2\n",
            "add r5, r5, r5, lsl #1\n",
            "add r5, r3, r5, lsl #3\n",
            "vldmia r5, {{s12-s17}}\n",
            "vmul.f32 s18, ",
            $x,
            ", ",
            $x,
            "\n",
            "vadd.f32 s12, s12, s18\n",
            "vmul.f32 s18, ",
            $y,
            ", ",
            $y,
            "\n",
            "vadd.f32 s13, s13, s18\n",
            "vmul.f32 s18, ",
            $z,
            ", ",
            $z,
            "\n",
            "vadd.f32 s14, s14, s18\n",
            "vmul.f32 s18, ",
            $x,
            ", ",
            $y,
            "\n",
            "vadd.f32 s15, s15, s18\n",
            "vmul.f32 s18, ",
            $x,
            ", ",
            $z,
            "\n",
            "vadd.f32 s16, s16, s18\n",
            "vmul.f32 s18, ",
            $y,
            ", ",
            $z,
            "\n",
            "vadd.f32 s17, s17, s18\n",
            "vstmia r5, {{s12-s17}}\n",
        )
    };
}

/// The next map entry of r2 (advanced): its edge block at `r4 + 36 k` gets `u v^T` of the
/// pair's gradients `u = (ux, uy, uz)`, `v = (vx, vy, vz)` (products in s21..s29, the block in
/// s12..s20), or its transpose where the entry has [`FLIP`](super::FLIP).
macro_rules! edge {
    ($ux:literal, $uy:literal, $uz:literal, $vx:literal, $vy:literal, $vz:literal) => {
        concat!(
            "ldrh r5, [r2], #2\n",
            "tst r5, #0x8000\n",
            "bic r5, r5, #0x8000\n",
            "add r5, r5, r5, lsl #3\n",
            "add r5, r4, r5, lsl #2\n",
            "vldmia r5, {{s12-s20}}\n",
            "vmul.f32 s21, ",
            $ux,
            ", ",
            $vx,
            "\n",
            "vmul.f32 s22, ",
            $ux,
            ", ",
            $vy,
            "\n",
            "vmul.f32 s23, ",
            $ux,
            ", ",
            $vz,
            "\n",
            "vmul.f32 s24, ",
            $uy,
            ", ",
            $vx,
            "\n",
            "vmul.f32 s25, ",
            $uy,
            ", ",
            $vy,
            "\n",
            "vmul.f32 s26, ",
            $uy,
            ", ",
            $vz,
            "\n",
            "vmul.f32 s27, ",
            $uz,
            ", ",
            $vx,
            "\n",
            "vmul.f32 s28, ",
            $uz,
            ", ",
            $vy,
            "\n",
            "vmul.f32 s29, ",
            $uz,
            ", ",
            $vz,
            "\n",
            "bne 1f\n",
            "vadd.f32 s12, s12, s21\n",
            "vadd.f32 s13, s13, s22\n",
            "vadd.f32 s14, s14, s23\n",
            "vadd.f32 s15, s15, s24\n",
            "vadd.f32 s16, s16, s25\n",
            "vadd.f32 s17, s17, s26\n",
            "vadd.f32 s18, s18, s27\n",
            "vadd.f32 s19, s19, s28\n",
            "vadd.f32 s20, s20, s29\n",
            "b 2f\n",
            "1:\n",
            "vadd.f32 s12, s12, s21\n",
            "vadd.f32 s13, s13, s24\n",
            "vadd.f32 s14, s14, s27\n",
            "vadd.f32 s15, s15, s22\n",
            "vadd.f32 s16, s16, s25\n",
            "vadd.f32 s17, s17, s28\n",
            "vadd.f32 s18, s18, s23\n",
            "vadd.f32 s19, s19, s26\n",
            "vadd.f32 s20, s20, s29\n",
            "2:\n",
            "vstmia r5, {{s12-s20}}\n",
        )
    };
}

/// A tetrahedron's blocks: its four corners' scaled gradients `w` (4 x `Vec3`), its corners'
/// node indices and its six map entries; node blocks of 6 x f32 at `nodes`, edge blocks of
/// 9 x f32 at `edges`. 237 instructions, 231 with every edge flipped: 7 to load and save,
/// 17 a corner, 27 an edge (26 flipped).
///
/// # Safety
/// Every corner indexes `nodes`, every map entry without the flip bit indexes `edges`, and
/// neither is aliased.
#[unsafe(naked)]
pub(super) unsafe extern "C" fn tetrahedron(
    w: *const Vec3,
    corners: *const u16,
    map: *const u16,
    nodes: *mut f32,
    edges: *mut f32,
) {
    // SAFETY: AAPCS: the arguments in r0..r3 and on the stack; r4, r5 and s16-s29 are saved
    // and restored, everything else written is caller-saved. No memory but the caller's
    // arrays.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "push {{r4, r5}}",
        "ldr r4, [sp, #8]",
        "vpush {{s16-s29}}",
        // w_0 = s0..s2, w_1 = s3..s5, w_2 = s6..s8, w_3 = s9..s11
        "vldmia r0, {{s0-s11}}",
        corner!("s0", "s1", "s2"),
        corner!("s3", "s4", "s5"),
        corner!("s6", "s7", "s8"),
        corner!("s9", "s10", "s11"),
        edge!("s0", "s1", "s2", "s3", "s4", "s5"),
        edge!("s0", "s1", "s2", "s6", "s7", "s8"),
        edge!("s0", "s1", "s2", "s9", "s10", "s11"),
        edge!("s3", "s4", "s5", "s6", "s7", "s8"),
        edge!("s3", "s4", "s5", "s9", "s10", "s11"),
        edge!("s6", "s7", "s8", "s9", "s10", "s11"),
        "vpop {{s16-s29}}",
        "pop {{r4, r5}}",
        "bx lr",
    )
}
