//! The volume loop: every tetrahedron's volume term added into its four nodes, after the
//! spring loop in every explicit step that has volume terms.
//!
//! Two implementations of the same arithmetic, bit for bit:
//! - `portable`: Rust, for every target but this one;
//! - `arm` (hard-float ARM only): Thumb-2 assembly, 102 instructions a tetrahedron on a
//!   Cortex-M4F where the compiler's loop took 146 (`examples/mps2-an386/volume.py` counts
//!   them under QEMU).
//!
//! The order of the operations is chosen for the assembly, and Rust follows it: the rate
//! `dD/dt = sum_a g_a . v_a`, with `g_0 = -(g_1 + g_2 + g_3)`, is one running sum of rounded
//! products in the corners' order, which is a chain of `VMLA.F32` and `VMLS.F32` (each rounds
//! its product before the add, as Rust's `a + b * c` does).

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
mod arm;
#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
mod portable;

use crate::math::Vec3;
use crate::tetrahedron::Tetrahedron;
use crate::volume::VolumeTerm;

/// Adds every volume term's forces (N) at positions `x` (m) and velocities `v` (m/s) into
/// `f`: the first `min(tets.len(), terms.len())` tetrahedra, each with its term. The same work
/// for any state; a tetrahedron whose term is zero adds zero.
///
/// # Safety
/// Every tetrahedron's nodes are below the lengths of `x`, `v` and `f`: a [`Mesh`]'s are
/// below its node count (checked when it was built or lent), and a step's slices are that
/// long (checked by its start).
///
/// [`Mesh`]: crate::Mesh
#[inline]
#[allow(unsafe_code)]
pub(crate) unsafe fn accumulate(
    tets: &[Tetrahedron],
    terms: &[VolumeTerm],
    x: &[Vec3],
    v: &[Vec3],
    f: &mut [Vec3],
) {
    // SAFETY: the pointers are of live slices, the forces' borrowed exclusively; `count`
    // tetrahedra and terms exist; the caller's bounds hold for every tetrahedron's nodes.
    // `Tetrahedron`, `VolumeTerm` and `Vec3` are `repr(C)`: 4 x u16 then f32, 2 x f32, and
    // 3 x f32.
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    unsafe {
        arm::volume_loop(
            tets.as_ptr(),
            tets.len().min(terms.len()),
            x.as_ptr(),
            v.as_ptr(),
            f.as_mut_ptr(),
            terms.as_ptr(),
        )
    }
    // SAFETY: the caller's bounds.
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    unsafe {
        portable::accumulate(tets, terms, x, v, f)
    }
}
