//! The block loops of the implicit step's assembled matrix
//! ([`Jacobian`](crate::integrate::Jacobian)): a tetrahedron's blocks added in, once a step,
//! and the product `q += (h D + h^2 K) p`, a 3 x 3 multiply a node and two an edge, the
//! innermost loop of every conjugate-gradient iteration of
//! [`ImplicitEuler::step_assembled`](crate::integrate::ImplicitEuler::step_assembled) and of
//! the haptic loop's compliance.
//!
//! Two implementations of the same arithmetic, bit for bit:
//! - `portable`: Rust, for every target but this one;
//! - `arm` (hard-float ARM only): Thumb-2 assembly. On a Cortex-M4F the product is 51
//!   instructions an edge and 24 a node where the compiler's loops took 83 and 37, and a
//!   tetrahedron's blocks 237 where its code took 534 (`bash firmware/mps-cores/count.sh`
//!   counts the stiff step under QEMU).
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

/// A tetrahedron's corner pairs, in the order of its edge map.
pub(crate) const PAIRS: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];

/// The high bit of an edge map entry: the spring runs from the pair's second corner to its
/// first.
pub(crate) const FLIP: u16 = 0x8000;

/// Adds a tetrahedron's Gauss-Newton blocks `w_a w_b^T` into the node blocks of its
/// `corners` (`w_a w_a^T`) and into the edge blocks its `map` names (in [`PAIRS`]' order, an
/// entry a spring index with [`FLIP`] where the spring runs the other way: then `w_b w_a^T`).
/// `w` is the corners' gradients scaled by the root of the term's `h^2 k + h c` over `36 V0`.
///
/// # Safety
/// Every corner is below `nodes.len()`, and every map entry without [`FLIP`] below
/// `edges.len()`.
#[inline]
#[allow(unsafe_code)]
pub(crate) unsafe fn add_tetrahedron(
    (nodes, edges): (&mut [[f32; 6]], &mut [[f32; 9]]),
    corners: [u16; 4],
    map: &[u16; 6],
    w: &[Vec3; 4],
) {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    // SAFETY: the caller's bounds; the pointers are of live arrays, the blocks borrowed
    // exclusively; `Vec3` is `repr(C)`, 3 x f32.
    unsafe {
        arm::tetrahedron(
            w.as_ptr(),
            corners.as_ptr(),
            map.as_ptr(),
            nodes.as_mut_ptr().cast(),
            edges.as_mut_ptr().cast(),
        );
    }
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    portable::add_tetrahedron((nodes, edges), corners, map, w);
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

/// `b += s`, both `xx yy zz xy xz yz`.
#[inline(always)]
pub(crate) fn add_symmetric(b: &mut [f32; 6], s: [f32; 6]) {
    b[0] += s[0];
    b[1] += s[1];
    b[2] += s[2];
    b[3] += s[3];
    b[4] += s[4];
    b[5] += s[5];
}

/// `u v^T + s I`, for `u` parallel to `v`, as `xx yy zz xy xz yz`.
#[inline(always)]
pub(crate) fn symmetric(u: Vec3, v: Vec3, s: f32) -> [f32; 6] {
    [
        u.x * v.x + s,
        u.y * v.y + s,
        u.z * v.z + s,
        u.x * v.y,
        u.x * v.z,
        u.y * v.z,
    ]
}
