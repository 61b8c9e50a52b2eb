//! The spring loop: every spring-damper's force added into its two nodes, the innermost loop
//! of every explicit step.
//!
//! Three implementations of the same arithmetic, bit for bit:
//! - `portable`: Rust, for every target but these two, and on x86-64 for the repulsive run and
//!   the last few springs;
//! - `x86` (x86-64): four springs at a time in SSE, the forces added in the springs' order;
//! - `arm` (hard-float ARM only): Thumb-2 assembly, 49 instructions an ordinary spring on a
//!   Cortex-M4F instead of about 100 (`firmware/mps2-an386/report.sh` fits them under QEMU).

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
mod arm;
#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
mod portable;
#[cfg(target_arch = "x86_64")]
mod x86;

use crate::math::Vec3;
use crate::mesh::Mesh;

/// Adds every spring-damper force of `mesh` into `force`, reading positions `x` (m) and
/// velocities `v` (m/s). Same work for any state.
#[inline]
pub(crate) fn accumulate(mesh: &Mesh<'_>, x: &[Vec3], v: &[Vec3], force: &mut [Vec3]) {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    if !arm::accumulate(mesh, x, v, force) {
        // A state shorter than its mesh, which every step refuses before it gets here
        // (`Error::StateMismatch`): NaN forces make the step report divergence, never a
        // force without its springs.
        force.fill(Vec3::new(f32::NAN, f32::NAN, f32::NAN));
    }
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    {
        let (ordinary, repulsive) = mesh.spring_runs();
        #[cfg(target_arch = "x86_64")]
        x86::accumulate(ordinary, x, v, force);
        #[cfg(not(target_arch = "x86_64"))]
        portable::accumulate::<false>(ordinary, x, v, force);
        portable::accumulate::<true>(repulsive, x, v, force);
    }
}

/// [`accumulate`] with each spring's length from its kept inverse length (1/m) in `inv`, one
/// a spring in the mesh's order, refined and kept ([`lengths`](crate::lengths)).
#[inline]
pub(crate) fn accumulate_refined(
    mesh: &Mesh<'_>,
    x: &[Vec3],
    v: &[Vec3],
    force: &mut [Vec3],
    inv: &mut [f32],
) {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    if !arm::accumulate_refined(mesh, x, v, force, inv) {
        // As in `accumulate`: refused before it gets here.
        force.fill(Vec3::new(f32::NAN, f32::NAN, f32::NAN));
    }
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    {
        let (ordinary, repulsive) = mesh.spring_runs();
        let (inv_o, inv_r) = inv.split_at_mut(ordinary.len().min(inv.len()));
        portable::accumulate_refined::<false>(ordinary, x, v, force, inv_o);
        portable::accumulate_refined::<true>(repulsive, x, v, force, inv_r);
    }
}
