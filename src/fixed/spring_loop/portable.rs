//! The fixed-point spring loop in Rust: the reference, run on the host and on cores without a
//! loop of their own; the Thumb-1 loop does the same operations bit for bit.

// Unchecked node indices: a FixedMesh guarantees its springs' nodes (see `accumulate`).
#![allow(unsafe_code)]

use crate::fixed::mesh::FixedSpring;
use crate::fixed::state::FixedNode;

/// Adds every spring's force into `f` and refines its inverse length in `r`; returns the
/// check word.
///
/// # Safety
/// Every spring's `i` and `j` are below `nodes.len()`.
#[inline(never)]
pub(crate) unsafe fn accumulate(
    springs: &[FixedSpring],
    nodes: &mut [FixedNode],
    r: &mut [u32],
    shift: u32,
) -> u32 {
    let mut check = 0u32;
    let half = (1i32 << shift) >> 1;
    for (s, rk) in springs.iter().zip(r.iter_mut()) {
        let (i, j) = (s.i() as usize, s.j() as usize);
        // SAFETY: the caller's bounds.
        let (xi, xj) = unsafe { (nodes.get_unchecked(i).x, nodes.get_unchecked(j).x) };
        // Scalars, not arrays: the compiler keeps them in registers on the Cortex-M0.
        let dx = xj[0].wrapping_sub(xi[0]).wrapping_add(half) >> shift;
        let dy = xj[1].wrapping_sub(xi[1]).wrapping_add(half) >> shift;
        let dz = xj[2].wrapping_sub(xi[2]).wrapping_add(half) >> shift;
        let l2 = (dx.wrapping_mul(dx) as u32)
            .wrapping_add(dy.wrapping_mul(dy) as u32)
            .wrapping_add(dz.wrapping_mul(dz) as u32)
            >> 12;
        let r0 = *rk;
        let q = (r0.wrapping_mul(r0) >> 12).wrapping_mul(l2);
        let r1 = (((3u32 << 30).wrapping_sub(q) >> 16)
            .wrapping_mul(r0)
            .wrapping_add(1 << 14))
            >> 15;
        let q = (r1.wrapping_mul(r1) >> 12).wrapping_mul(l2);
        let r1 = (((3u32 << 30).wrapping_sub(q) >> 16)
            .wrapping_mul(r1)
            .wrapping_add(1 << 14))
            >> 15;
        *rk = r1;
        let rest = s.rest as u32;
        let rho = rest.wrapping_mul(r1);
        let rate = rest.wrapping_mul(r0).wrapping_sub(rho) as i32;
        check |= (dx.wrapping_add(1 << 15) | dy.wrapping_add(1 << 15) | dz.wrapping_add(1 << 15))
            as u32
            | rho >> 12;
        let strain = (1i32 << 27).wrapping_sub(rho as i32);
        // rate / rho_before, to first order: rate (2 - rho_before).
        let inverse = (1u32 << 28).wrapping_sub(rho.wrapping_add(rate as u32)) as i32;
        let rate = (rate >> 13).wrapping_mul(inverse >> 14) >> 13;
        let a = ((s.stiffness as i32).wrapping_mul(strain >> 11) >> 10)
            .wrapping_add((s.damping as i32).wrapping_mul(rate) >> 8);
        let (a_hi, a_lo) = (a >> 16, a & 0xffff);
        let fx = a_hi
            .wrapping_mul(dx)
            .wrapping_add(a_lo.wrapping_mul(dx) >> 16);
        let fy = a_hi
            .wrapping_mul(dy)
            .wrapping_add(a_lo.wrapping_mul(dy) >> 16);
        let fz = a_hi
            .wrapping_mul(dz)
            .wrapping_add(a_lo.wrapping_mul(dz) >> 16);
        // SAFETY: the caller's bounds; i and j may be equal only in a mesh no conversion
        // makes (a spring needs two nodes), and then the two writes are sequential anyway.
        unsafe {
            let fi = &mut nodes.get_unchecked_mut(i).f;
            fi[0] = fi[0].wrapping_add(fx);
            fi[1] = fi[1].wrapping_add(fy);
            fi[2] = fi[2].wrapping_add(fz);
            let fj = &mut nodes.get_unchecked_mut(j).f;
            fj[0] = fj[0].wrapping_sub(fx);
            fj[1] = fj[1].wrapping_sub(fy);
            fj[2] = fj[2].wrapping_sub(fz);
        }
    }
    check
}
