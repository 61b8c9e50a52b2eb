//! The fixed-point spring loop: every spring's force added into its two nodes, in `i32`
//! with 32-bit products only (the Cortex-M0's `MULS`), the same instructions for any state.
//!
//! For a spring from node `i` to `j`, in the mesh's length units (`d = (x_j - x_i) >> S`
//! rounded,
//! `e = (h_j - h_i) >> (S + E)`, components below 2^15):
//! - `R`, the kept inverse length `2^27 / |d|`, takes one Newton step for `1 / sqrt(l^2)`:
//!   `R (3 - l^2 R^2 / 2^54) / 2`, with `l^2 R^2` formed from the upper bits of each factor;
//!   from last step's value it starts within the step's length change `c` and ends within
//!   `1.5 c^2` (1.5e-4 for a 1% change) plus the products' rounding, 2^-15;
//! - `1 - rho = 1 - rest R / 2^27` is the strain term of `k (l - l0) d / l = k (1 - l0 / l) d`,
//!   and `delta = (e . d) R^2 / 2^27` the damping term of `c ((v_j - v_i) . n) n`;
//! - `a = K (1 - rho) / 2^9 + C delta / 2^6` (`1 - rho` to 2^-15, `delta` to 2^-12, `K` and `C`
//!   15 bits), and the force `a d / 2^16` comes from two products, the upper and the lower 16
//!   bits of `a`, so that it keeps `a`'s precision.
//!
//! The returned check word collects, ORed, each value that must stay in its range, offset to
//! be non-negative: a bit at 16 or above means some spring left it (a component of its vector
//! past twice the longest rest length, compressed below half its own rest length, or its ends
//! parting faster than an eighth of the longest rest length a step), and the step reports it.

// Unchecked node indices: a FixedMesh guarantees its springs' nodes (see `accumulate`).
#![allow(unsafe_code)]

use super::mesh::FixedSpring;

/// Adds every spring's force into `f` and refines its inverse length in `r`; returns the
/// check word.
///
/// # Safety
/// Every spring's `i` and `j` are below `x.len()`, `h.len()` and `f.len()`.
#[inline(never)]
pub(crate) unsafe fn accumulate(
    springs: &[FixedSpring],
    x: &[[i32; 3]],
    h: &[[i32; 3]],
    f: &mut [[i32; 3]],
    r: &mut [u32],
    shift: u32,
    extra: u32,
) -> u32 {
    let mut check = 0u32;
    let (lx, le) = (shift, shift + extra);
    let half = (1i32 << lx) >> 1;
    for (s, rk) in springs.iter().zip(r.iter_mut()) {
        let (i, j) = (s.i as usize, s.j as usize);
        // SAFETY: the caller's bounds.
        let (xi, xj, hi, hj) = unsafe {
            (
                x.get_unchecked(i),
                x.get_unchecked(j),
                h.get_unchecked(i),
                h.get_unchecked(j),
            )
        };
        // Scalars, not arrays: the compiler keeps them in registers on the Cortex-M0.
        let dx = xj[0].wrapping_sub(xi[0]).wrapping_add(half) >> lx;
        let dy = xj[1].wrapping_sub(xi[1]).wrapping_add(half) >> lx;
        let dz = xj[2].wrapping_sub(xi[2]).wrapping_add(half) >> lx;
        check |=
            (dx.wrapping_add(1 << 15) | dy.wrapping_add(1 << 15) | dz.wrapping_add(1 << 15)) as u32;
        let l2 = (dx.wrapping_mul(dx) as u32)
            .wrapping_add(dy.wrapping_mul(dy) as u32)
            .wrapping_add(dz.wrapping_mul(dz) as u32);
        let r0 = *rk;
        let r2 = r0.wrapping_mul(r0);
        let l2s = l2 >> 12;
        let q = (r2 >> 12).wrapping_mul(l2s);
        let r1 = (((3u32 << 30).wrapping_sub(q) >> 16).wrapping_mul(r0) + (1 << 14)) >> 15;
        let q = (r1.wrapping_mul(r1) >> 12).wrapping_mul(l2s);
        let r1 = (((3u32 << 30).wrapping_sub(q) >> 16).wrapping_mul(r1) + (1 << 14)) >> 15;
        *rk = r1;
        let rho = (s.rest as u32).wrapping_mul(r1);
        check |= rho >> 12;
        let strain = (1i32 << 27).wrapping_sub(rho as i32);
        let ex = hj[0].wrapping_sub(hi[0]) >> le;
        let ey = hj[1].wrapping_sub(hi[1]) >> le;
        let ez = hj[2].wrapping_sub(hi[2]) >> le;
        let dot = ex
            .wrapping_mul(dx)
            .wrapping_add(ey.wrapping_mul(dy))
            .wrapping_add(ez.wrapping_mul(dz));
        check |= (dot >> 10).wrapping_add(1 << 15) as u32;
        let delta = (dot >> 9).wrapping_mul((r2 >> 18) as i32);
        let a = ((s.stiffness as i32).wrapping_mul(strain >> 12) >> 9)
            .wrapping_add((s.damping as i32).wrapping_mul(delta >> 15) >> 6);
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
            let fi = f.get_unchecked_mut(i);
            fi[0] = fi[0].wrapping_add(fx);
            fi[1] = fi[1].wrapping_add(fy);
            fi[2] = fi[2].wrapping_add(fz);
            let fj = f.get_unchecked_mut(j);
            fj[0] = fj[0].wrapping_sub(fx);
            fj[1] = fj[1].wrapping_sub(fy);
            fj[2] = fj[2].wrapping_sub(fz);
        }
    }
    check
}

/// The first spring whose values leave their ranges, for naming a node after a failed check:
/// the same checks as [`accumulate`], spring by spring, on the state before the step's
/// refinement (`r` as it was).
pub(crate) fn first_out_of_range(
    springs: &[FixedSpring],
    x: &[[i32; 3]],
    h: &[[i32; 3]],
    r: &[u32],
    shift: u32,
    extra: u32,
) -> Option<u16> {
    let last = x.len().min(h.len()).checked_sub(1)?;
    springs.iter().zip(r).find_map(|(s, &r0)| {
        let (i, j) = ((s.i as usize).min(last), (s.j as usize).min(last));
        let half = (1i32 << shift) >> 1;
        let d = [0, 1, 2].map(|c| x[j][c].wrapping_sub(x[i][c]).wrapping_add(half) >> shift);
        let e = [0, 1, 2].map(|c| h[j][c].wrapping_sub(h[i][c]) >> (shift + extra));
        let dot = (0..3).fold(0i32, |a, c| a.wrapping_add(e[c].wrapping_mul(d[c])));
        let bad = d.iter().any(|v| v.unsigned_abs() >= 1 << 15)
            || (s.rest as u32).wrapping_mul(r0) >= 1 << 28
            || (dot >> 10).unsigned_abs() >= 1 << 15;
        bad.then_some(s.i)
    })
}
