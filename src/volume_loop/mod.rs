//! The volume loop: every tetrahedron's volume term added into its four nodes, after the
//! spring loop in every explicit step that has volume terms.
//!
//! Two implementations of the same arithmetic, bit for bit:
//! - `portable`: Rust, for every target but this one;
//! - `arm` (hard-float ARM only): Thumb-2 assembly, 101 instructions a tetrahedron on a
//!   Cortex-M4F where the compiler's loop took 146, and 80 for a mesh whose terms have no
//!   damper (`firmware/mps2-an386/volume.py` counts them under QEMU).
//!
//! A mesh whose terms are all undamped (`c_v = 0`, as [`Damping::Ratio`] sets them) takes a
//! loop without the rate: it never reads the velocities. Which loop runs is a property of the
//! mesh, never of the state.
//!
//! The order of the operations is chosen for the assembly, and Rust follows it: `D - D0` is
//! one running sum from `-6 V0`, and the rate `dD/dt = sum_a g_a . v_a`, with
//! `g_0 = -(g_1 + g_2 + g_3)`, one running sum of rounded products in the corners' order; each
//! is a chain of `VMLA.F32` and `VMLS.F32` (which round their product before the add, as
//! Rust's `a + b * c` does).
//!
//! [`Damping::Ratio`]: crate::material::Damping::Ratio

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
mod arm;
#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
mod portable;

use crate::math::Vec3;
use crate::tetrahedron::Tetrahedron;
use crate::volume::VolumeTerm;

/// Adds every volume term's forces (N) at positions `x` (m) and velocities `v` (m/s) into
/// `f`: the first `min(tets.len(), terms.len())` tetrahedra, each with its term. The same work
/// for any state; a tetrahedron whose term is zero adds zero. Unless `damped`, the dampers are
/// taken as zero and `v` is not read.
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
    damped: bool,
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
        let count = tets.len().min(terms.len());
        let (t, x, v, f, k) = (
            tets.as_ptr(),
            x.as_ptr(),
            v.as_ptr(),
            f.as_mut_ptr(),
            terms.as_ptr(),
        );
        if damped {
            arm::damped_loop(t, count, x, v, f, k)
        } else {
            arm::undamped_loop(t, count, x, v, f, k)
        }
    }
    // SAFETY: the caller's bounds.
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    unsafe {
        if damped {
            portable::accumulate::<true>(tets, terms, x, v, f)
        } else {
            portable::accumulate::<false>(tets, terms, x, v, f)
        }
    }
}
