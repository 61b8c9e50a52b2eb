//! The block loop: the assembled matrix's product `q += (h D + h^2 K) p`, a 3 x 3 multiply a
//! node and two an edge, the innermost loop of every conjugate-gradient iteration of
//! [`ImplicitEuler::step_assembled`](crate::integrate::ImplicitEuler::step_assembled) and of
//! the haptic loop's compliance.
//!
//! Two implementations of the same arithmetic, bit for bit:
//! - `portable`: Rust, for every target but this one;
//! - `arm` (hard-float ARM only): Thumb-2 assembly, 51 instructions an edge and 24 a node on a
//!   Cortex-M4F where the compiler's loops took 83 and 37 (`bash firmware/mps-cores/count.sh`
//!   counts the stiff step under QEMU).
//!
//! Each row is the rounded products summed left to right, `(a x + b y) + c z`, then added
//! into `q`: the order both follow.

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
mod arm;
#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
mod portable;

use crate::math::Vec3;
use crate::mesh::Mesh;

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
