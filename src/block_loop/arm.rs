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
//! A tetrahedron is one call, its gradients and then its blocks, unrolled over its corners and
//! edges: 307 instructions where the compiler's gradients took 213 and its blocks 534. A
//! spring's blocks are 83 where the compiler's took 170. A node block's diagonal gets `w w`
//! where the portable loop
//! adds `w w + 0`, the same bits: a square is never `-0`.

#![allow(unsafe_code)]

use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::spring::{Spring, MIN_LENGTH};

/// The springs' blocks as the portable loop. Returns `false`, touching nothing, when `x` or
/// `nodes` is shorter than the mesh's node count.
pub(super) fn add_springs(
    mesh: &Mesh<'_>,
    x: &[Vec3],
    (hh, h): (f32, f32),
    (nodes, edges): (&mut [[f32; 6]], &mut [[f32; 9]]),
) -> bool {
    let n = mesh.node_count();
    if x.len() < n || nodes.len() < n {
        return false;
    }
    let (ordinary, repulsive) = mesh.spring_runs();
    let first = ordinary.len().min(edges.len());
    let rest = repulsive.len().min(edges.len() - first);
    let (head, tail) = edges.split_at_mut(first);
    for (run, count, blocks, gate) in [(ordinary, first, head, 0.0), (repulsive, rest, tail, 1.0)] {
        // SAFETY: the pointers are of live slices, the blocks borrowed exclusively; `count`
        // springs of `run` and edges of `blocks` exist; every spring of a `Mesh` has
        // `i, j < mesh.node_count()` (its invariant), and `x` and `nodes` are at least that
        // long. `Spring` and `Vec3` are `repr(C)`; the blocks are arrays of f32.
        unsafe {
            spring_blocks(
                run.as_ptr(),
                count,
                x.as_ptr(),
                nodes.as_mut_ptr().cast(),
                blocks.as_mut_ptr().cast(),
                &[hh, h, MIN_LENGTH, gate],
            );
        }
    }
    true
}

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

/// Node block `+= (s9..s14)`, the node `$i`'s at `r3 + 24 i` (r9 = 24).
macro_rules! into_node {
    ($i:literal) => {
        concat!(
            "mla r10, ",
            $i,
            ", r9, r3\n",
            "vldmia r10, {{s0-s5}}\n",
            "vadd.f32 s0, s0, s9\n",
            "vadd.f32 s1, s1, s10\n",
            "vadd.f32 s2, s2, s11\n",
            "vadd.f32 s3, s3, s12\n",
            "vadd.f32 s4, s4, s13\n",
            "vadd.f32 s5, s5, s14\n",
            "vstmia r10, {{s0-s5}}\n",
        )
    };
}

/// `count` springs at positions `x`: each one's `B = a I + b n n^T` added into its two node
/// blocks (6 x f32 at `nodes`) and `-B` stored as its edge block (9 x f32, the next of
/// `edges`). `params` is `h^2, h, MIN_LENGTH` and a gate: where it is not 0 (the repulsive
/// springs), a spring counts only while `l^2 < l0^2`. 83 instructions a spring, 88 gated.
///
/// # Safety
/// `springs` and `edges` hold `count` items, every spring's `i` and `j` index `x` and
/// `nodes`, and the blocks are not aliased.
#[unsafe(naked)]
unsafe extern "C" fn spring_blocks(
    springs: *const Spring,
    count: usize,
    x: *const Vec3,
    nodes: *mut f32,
    edges: *mut f32,
    params: &[f32; 4],
) {
    // SAFETY: AAPCS: the arguments in r0..r3 and on the stack; r4-r11 and s16-s28 are saved
    // and restored, everything else written is caller-saved. No memory but the caller's
    // arrays.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "push {{r4-r11}}",
        "ldr r4, [sp, #32]",
        "ldr r12, [sp, #36]",
        "vpush {{s16-s28}}",
        // s26 = h^2, s27 = h, s28 = MIN_LENGTH, r8 the gate's bits, s24 = 1, s25 = 0
        "vldmia r12, {{s26-s28}}",
        "ldr r8, [r12, #12]",
        "vmov.f32 s24, #1.0",
        "movs r12, #0",
        "vmov s25, r12",
        "add.w r1, r0, r1, lsl #4",
        "movs r5, #12",
        "movs r9, #24",
        "cmp r0, r1",
        "beq 2f",
        "1:",
        "ldrh r6, [r0]",
        "ldrh r7, [r0, #2]",
        "adds r0, #4",
        // s0 = l0, s1 = k, s2 = c
        "vldmia r0!, {{s0-s2}}",
        "mla r10, r6, r5, r2",
        "mla r11, r7, r5, r2",
        "vldmia r10, {{s3-s5}}",
        "vldmia r11, {{s6-s8}}",
        // d = x_j - x_i, s9 = l^2, s10 = l, s11 = 1 / l
        "vsub.f32 s6, s6, s3",
        "vsub.f32 s7, s7, s4",
        "vsub.f32 s8, s8, s5",
        "vmul.f32 s9, s6, s6",
        "vmul.f32 s10, s7, s7",
        "vadd.f32 s9, s9, s10",
        "vmul.f32 s10, s8, s8",
        "vadd.f32 s9, s9, s10",
        "vsqrt.f32 s10, s9",
        "vdiv.f32 s11, s24, s10",
        "vcmp.f32 s10, s28",
        "vmrs APSR_nzcv, fpscr",
        "it le",
        "vmovle.f32 s11, s25",
        // s12 = l0 / l, s13 = its lateral (1 - l0/l)^+, s14 = on
        "vmul.f32 s12, s0, s11",
        "vsub.f32 s13, s24, s12",
        "vcmp.f32 s12, s24",
        "vmrs APSR_nzcv, fpscr",
        "it pl",
        "vmovpl.f32 s13, s25",
        "vmov.f32 s14, s24",
        "cmp r8, #0",
        "beq 3f",
        "vmul.f32 s15, s0, s0",
        "vcmp.f32 s9, s15",
        "vmrs APSR_nzcv, fpscr",
        "it pl",
        "vmovpl.f32 s14, s25",
        "3:",
        // s16 = a, s17 = b
        "vmul.f32 s15, s26, s1",
        "vmul.f32 s16, s15, s13",
        "vmul.f32 s16, s16, s14",
        "vmul.f32 s17, s15, s12",
        "vmul.f32 s18, s27, s2",
        "vadd.f32 s17, s17, s18",
        "vmul.f32 s17, s17, s14",
        // n = d / l, u = n b, the block xx yy zz xy xz yz in s9..s14
        "vmul.f32 s6, s6, s11",
        "vmul.f32 s7, s7, s11",
        "vmul.f32 s8, s8, s11",
        "vmul.f32 s3, s6, s17",
        "vmul.f32 s4, s7, s17",
        "vmul.f32 s5, s8, s17",
        "vmul.f32 s9, s3, s6",
        "vadd.f32 s9, s9, s16",
        "vmul.f32 s10, s4, s7",
        "vadd.f32 s10, s10, s16",
        "vmul.f32 s11, s5, s8",
        "vadd.f32 s11, s11, s16",
        "vmul.f32 s12, s3, s7",
        "vmul.f32 s13, s3, s8",
        "vmul.f32 s14, s4, s8",
        into_node!("r6"),
        into_node!("r7"),
        // -B, row-major
        "vneg.f32 s0, s9",
        "vneg.f32 s1, s12",
        "vneg.f32 s2, s13",
        "vmov.f32 s3, s1",
        "vneg.f32 s4, s10",
        "vneg.f32 s5, s14",
        "vmov.f32 s6, s2",
        "vmov.f32 s7, s5",
        "vneg.f32 s8, s11",
        "vstmia r4!, {{s0-s8}}",
        "cmp r0, r1",
        "bne 1b",
        "2:",
        "vpop {{s16-s28}}",
        "pop {{r4-r11}}",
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

/// Corner `$k`'s position (at `r0 + 12 i`, `i` its index at `r1 + 2 k`; r6 = 12) into
/// `$regs`.
macro_rules! position {
    ($k:literal, $regs:literal) => {
        concat!(
            "ldrh r5, [r1, #",
            $k,
            "]\n",
            "mla r5, r5, r6, r0\n",
            "vldmia r5, {{",
            $regs,
            "}}\n",
        )
    };
}

/// `$d = $a $b - $c $e`, through s21: a cross product's component.
macro_rules! cross {
    ($d:literal, $a:literal, $b:literal, $c:literal, $e:literal) => {
        concat!(
            "vmul.f32 ",
            $d,
            ", ",
            $a,
            ", ",
            $b,
            "\n",
            "vmul.f32 s21, ",
            $c,
            ", ",
            $e,
            "\n",
            "vsub.f32 ",
            $d,
            ", ",
            $d,
            ", s21\n",
        )
    };
}

/// A tetrahedron's blocks at positions `x`: its corners' node indices, its six map entries,
/// and `root`; node blocks of 6 x f32 at `nodes`, edge blocks of 9 x f32 at `edges`. The
/// gradients first, as [`gradients`](crate::volume::gradients): `e_k = x_k - x_0`,
/// `g_1 = e_2 x e_3`, `g_2 = e_3 x e_1`, `g_3 = e_1 x e_2`, `g_0 = -((g_1 + g_2) + g_3)`, each
/// times `root` into `w`. 307 instructions, 301 with every edge flipped: 8 to load and save,
/// 12 the positions, 9 the edges, 27 the cross products, 9 `g_0`, 12 `w`, then 17 a corner
/// and 27 an edge (26 flipped).
///
/// # Safety
/// Every corner indexes `x` and `nodes`, every map entry without the flip bit indexes
/// `edges`, and neither block array is aliased.
#[unsafe(naked)]
pub(super) unsafe extern "C" fn tetrahedron(
    x: *const Vec3,
    corners: *const u16,
    map: *const u16,
    nodes: *mut f32,
    edges: *mut f32,
    root: f32,
) {
    // SAFETY: AAPCS (VFP): the arguments in r0..r3, on the stack and in s0; r4-r6 and
    // s16-s29 are saved and restored, everything else written is caller-saved. No memory
    // but the caller's arrays.
    core::arch::naked_asm!(
        ".fpu fpv4-sp-d16",
        "push {{r4-r6}}",
        "ldr r4, [sp, #12]",
        "vpush {{s16-s29}}",
        "vmov.f32 s29, s0",
        "movs r6, #12",
        // x_0 = s0..s2, x_1 = s12..s14, x_2 = s15..s17, x_3 = s18..s20
        position!("0", "s0-s2"),
        position!("2", "s12-s14"),
        position!("4", "s15-s17"),
        position!("6", "s18-s20"),
        // e_1 = s12..s14, e_2 = s15..s17, e_3 = s18..s20
        "vsub.f32 s12, s12, s0",
        "vsub.f32 s13, s13, s1",
        "vsub.f32 s14, s14, s2",
        "vsub.f32 s15, s15, s0",
        "vsub.f32 s16, s16, s1",
        "vsub.f32 s17, s17, s2",
        "vsub.f32 s18, s18, s0",
        "vsub.f32 s19, s19, s1",
        "vsub.f32 s20, s20, s2",
        // g_1 = s3..s5, g_2 = s6..s8, g_3 = s9..s11
        cross!("s3", "s16", "s20", "s17", "s19"),
        cross!("s4", "s17", "s18", "s15", "s20"),
        cross!("s5", "s15", "s19", "s16", "s18"),
        cross!("s6", "s19", "s14", "s20", "s13"),
        cross!("s7", "s20", "s12", "s18", "s14"),
        cross!("s8", "s18", "s13", "s19", "s12"),
        cross!("s9", "s13", "s17", "s14", "s16"),
        cross!("s10", "s14", "s15", "s12", "s17"),
        cross!("s11", "s12", "s16", "s13", "s15"),
        // g_0 = s0..s2
        "vadd.f32 s0, s3, s6",
        "vadd.f32 s0, s0, s9",
        "vneg.f32 s0, s0",
        "vadd.f32 s1, s4, s7",
        "vadd.f32 s1, s1, s10",
        "vneg.f32 s1, s1",
        "vadd.f32 s2, s5, s8",
        "vadd.f32 s2, s2, s11",
        "vneg.f32 s2, s2",
        // w_a = g_a root: w_0 = s0..s2, w_1 = s3..s5, w_2 = s6..s8, w_3 = s9..s11
        "vmul.f32 s0, s0, s29",
        "vmul.f32 s1, s1, s29",
        "vmul.f32 s2, s2, s29",
        "vmul.f32 s3, s3, s29",
        "vmul.f32 s4, s4, s29",
        "vmul.f32 s5, s5, s29",
        "vmul.f32 s6, s6, s29",
        "vmul.f32 s7, s7, s29",
        "vmul.f32 s8, s8, s29",
        "vmul.f32 s9, s9, s29",
        "vmul.f32 s10, s10, s29",
        "vmul.f32 s11, s11, s29",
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
        "pop {{r4-r6}}",
        "bx lr",
    )
}
