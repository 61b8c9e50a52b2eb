//! The conjugate-gradient loops of [`ImplicitEuler`](crate::integrate::ImplicitEuler): the
//! dot product, the update of the solution and the residual, and the next search direction,
//! each a pass over the nodes in every iteration beside the matrix's product
//! ([`block_loop`](crate::block_loop)).
//!
//! Two implementations of the same arithmetic, bit for bit:
//! - `portable`: Rust, for every target but this one;
//! - `arm` (hard-float ARM only): Thumb-2 assembly, 10, 28 and 18 instructions a node on a
//!   Cortex-M4F where the compiler's loops took 13, 48 and 30 (`bash
//!   firmware/mps-cores/count.sh` counts the stiff step under QEMU).
//!
//! The sums run over the nodes in order, each term rounded before it is added.

#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
mod arm;
#[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
mod portable;

use crate::math::Vec3;

/// `sum a_i . b_i` over the shorter of `a` and `b`, from `-0` as `Iterator::sum` starts.
#[inline]
pub(crate) fn dot(a: &[Vec3], b: &[Vec3]) -> f32 {
    let n = a.len().min(b.len());
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    // SAFETY: `n` elements of each live slice.
    #[allow(unsafe_code)]
    let d = unsafe { arm::dot(n, a.as_ptr(), b.as_ptr()) };
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    let d = portable::dot(&a[..n], &b[..n]);
    d
}

/// A CG step along `p`: `u += alpha p`, `r -= alpha q`, and returns `sum |r_i|^2 inv_i`
/// (the new `r . z` of the Jacobi-preconditioned residual), over the shortest slice.
#[inline]
pub(crate) fn update(
    (u, r): (&mut [Vec3], &mut [Vec3]),
    (p, q): (&[Vec3], &[Vec3]),
    inverse: &[f32],
    alpha: f32,
) -> f32 {
    let n = u
        .len()
        .min(r.len())
        .min(p.len())
        .min(q.len())
        .min(inverse.len());
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    // SAFETY: `n` elements of each live slice, `u` and `r` borrowed exclusively.
    #[allow(unsafe_code)]
    let rz = unsafe {
        arm::update(
            n,
            u.as_mut_ptr(),
            r.as_mut_ptr(),
            p.as_ptr(),
            q.as_ptr(),
            inverse.as_ptr(),
            alpha,
        )
    };
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    let rz = portable::update(
        (&mut u[..n], &mut r[..n]),
        (&p[..n], &q[..n]),
        &inverse[..n],
        alpha,
    );
    rz
}

/// The next search direction `p = (inv r + beta p) live`, over the shortest slice: `live`
/// is 1, or 0 once the solve has converged as far as f32 goes.
#[inline]
pub(crate) fn direction(p: &mut [Vec3], r: &[Vec3], inverse: &[f32], beta: f32, live: f32) {
    let n = p.len().min(r.len()).min(inverse.len());
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    // SAFETY: `n` elements of each live slice, `p` borrowed exclusively.
    #[allow(unsafe_code)]
    unsafe {
        arm::direction(n, p.as_mut_ptr(), r.as_ptr(), inverse.as_ptr(), beta, live);
    }
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    portable::direction(&mut p[..n], &r[..n], &inverse[..n], beta, live);
}
