//! The block loops of the implicit step's assembled matrix
//! ([`Jacobian`](crate::integrate::Jacobian)): a spring's and a tetrahedron's blocks added in,
//! once a step, and the product `q += (h D + h^2 K) p`, a 3 x 3 multiply a node and two an edge, the
//! innermost loop of every conjugate-gradient iteration of
//! [`ImplicitEuler::step_assembled`](crate::integrate::ImplicitEuler::step_assembled) and of
//! the haptic loop's compliance.
//!
//! Two implementations of the same arithmetic, bit for bit:
//! - `portable`: Rust, for every target but this one;
//! - `arm` (hard-float ARM only): Thumb-2 assembly. On a Cortex-M4F the product is 51
//!   instructions an edge and 24 a node where the compiler's loops took 83 and 37; a spring's
//!   blocks 83 where its code took 170; a tetrahedron's gradients and blocks 307 where its
//!   code took 213 and 534 (`bash firmware/mps-cores/count.sh` counts the stiff step under
//!   QEMU).
//!
//! Each row of the product is the rounded products summed left to right, `(a x + b y) + c z`,
//! then added into `q`; each block entry gets its rounded product added: the order both
//! follow.

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
mod arm;
#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
mod portable;

use crate::math::Vec3;
use crate::mesh::Mesh;
use crate::tetrahedron::Tetrahedron;

/// A tetrahedron's corner pairs, in the order of its edge map.
pub(crate) const PAIRS: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];

/// The high bit of an edge map entry: the spring runs from the pair's second corner to its
/// first.
pub(crate) const FLIP: u16 = 0x8000;

/// Adds a tetrahedron's Gauss-Newton blocks `w_a w_b^T` into the node blocks of its
/// corners (`w_a w_a^T`) and into the edge blocks its `map` names (in [`PAIRS`]' order, an
/// entry a spring index with [`FLIP`] where the spring runs the other way: then `w_b w_a^T`).
/// `w_a` is corner `a`'s volume gradient at the positions `x` (m), by
/// [`gradients`](crate::volume::gradients), times `root` (kg^(1/2)/m^2), the root of the
/// term's `h^2 k + h c` over `36 V0`, so that `w_a w_b^T` is in kg.
///
/// # Safety
/// Every corner of `t` is below `x.len()` and `nodes.len()`, and every map entry without [`FLIP`]
/// below `edges.len()`.
#[inline]
#[allow(unsafe_code)]
pub(crate) unsafe fn add_tetrahedron(
    x: &[Vec3],
    (nodes, edges): (&mut [[f32; 6]], &mut [[f32; 9]]),
    t: &Tetrahedron,
    map: &[u16; 6],
    root: f32,
) {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    // SAFETY: the caller's bounds; the pointers are of live arrays, the blocks borrowed
    // exclusively; `Vec3` is `repr(C)`, 3 x f32.
    unsafe {
        arm::tetrahedron(
            x.as_ptr(),
            t.nodes.as_ptr(),
            map.as_ptr(),
            nodes.as_mut_ptr().cast(),
            edges.as_mut_ptr().cast(),
            root,
        );
    }
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    portable::add_tetrahedron(x, (nodes, edges), t, map, root);
}

/// Each spring's blocks at the positions `x` (m), with `coeffs` `(h^2, h)` (s^2, s):
/// `B = a I + b n n^T` (`a = h^2 k (1 - l0/l)^+`, `b = h^2 k l0/l + h c`, `n` its unit
/// direction) added into both its nodes' blocks, and `-B` written as its edge's, row-major.
/// A repulsive spring counts only while shorter than its rest length. The first
/// `min(springs, edges)` springs. Each node block's entry gets its rounded terms added in
/// the spring's order; `a` and `b` are rounded left to right, `((h^2 k) x) y`.
#[inline]
pub(crate) fn add_springs(
    mesh: &Mesh<'_>,
    x: &[Vec3],
    coeffs: (f32, f32),
    blocks: (&mut [[f32; 6]], &mut [[f32; 9]]),
) {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    if !arm::add_springs(mesh, x, coeffs, (&mut *blocks.0, &mut *blocks.1)) {
        // Positions or blocks shorter than the mesh, which every step refuses before it gets
        // here: NaN blocks make the step report divergence.
        blocks.0.fill([f32::NAN; 6]);
    }
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    portable::add_springs(mesh, x, coeffs, blocks);
}

/// `q += A p`, `A` the blocks: `nodes[i]` (symmetric, `xx yy zz xy xz yz`) on node `i`'s
/// diagonal, `edges[k]` (row-major) at spring `k`'s `(i, j)` and its transpose at `(j, i)`.
/// The first `min(q, p, nodes)` nodes and `min(springs, edges)` edges; the same work for any
/// values.
#[inline]
pub(crate) fn add_product(
    mesh: &Mesh<'_>,
    (nodes, edges): (&[[f32; 6]], &[[f32; 9]]),
    p: &[Vec3],
    q: &mut [Vec3],
) {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    if !arm::add_product(mesh, (nodes, edges), p, q) {
        // A vector shorter than its mesh, which every step refuses before it gets here
        // (`Error::StateMismatch`): NaN products make the step report divergence, never a
        // product without its edges.
        q.fill(Vec3::new(f32::NAN, f32::NAN, f32::NAN));
    }
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    portable::add_product(mesh, (nodes, edges), p, q);
}
