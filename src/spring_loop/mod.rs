//! The spring loop: every spring-damper's force added into its two nodes, the innermost loop
//! of every explicit step.
//!
//! Two implementations of the same arithmetic, bit for bit:
//! - [`portable`]: Rust, for every target, and for the repulsive run everywhere;
//! - `arm` (hard-float ARM only): the ordinary run in Thumb-2 assembly, 48 instructions a
//!   spring on a Cortex-M4F instead of about 100 (`examples/mps2-an386/report.sh` counts both
//!   under QEMU).

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
mod arm;
pub(crate) mod portable;

use crate::math::Vec3;
use crate::mesh::Mesh;

/// Adds every spring-damper force of `mesh` into `force`, reading positions `x` (m) and
/// velocities `v` (m/s). Same work for any state.
#[inline]
pub(crate) fn accumulate(mesh: &Mesh<'_>, x: &[Vec3], v: &[Vec3], force: &mut [Vec3]) {
    let (ordinary, repulsive) = mesh.spring_runs();
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    let done = arm::accumulate(mesh, x, v, force);
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    let done = false;
    if !done {
        portable::accumulate::<false>(ordinary, x, v, force);
    }
    portable::accumulate::<true>(repulsive, x, v, force);
}
