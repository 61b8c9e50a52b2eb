//! The ordinary spring loop on x86-64, four springs at a time in SSE: the operations of
//! [`portable`](super::portable) lane by lane (SSE's `+ - * /` and square root are IEEE's, and
//! no multiply-add is fused), the forces then added into the nodes one spring after another in
//! the springs' order, as the portable loop adds them: the same bits (the golden hashes show
//! it). The gather of the nodes stays scalar; the arithmetic, about two thirds of a spring's
//! instructions, runs a quarter as often.

#![allow(unsafe_code)]

use crate::math::Vec3;
use crate::spring::{Spring, LENGTH_FLOOR};
use core::arch::x86_64::{
    __m128, _mm_add_ps, _mm_div_ps, _mm_loadu_ps, _mm_mul_ps, _mm_set1_ps, _mm_sqrt_ps,
    _mm_storeu_ps, _mm_sub_ps,
};

/// Four lanes of a component.
type Lanes = [f32; 4];

/// Adds the forces of `springs` (ordinary ones) into `force`, reading positions `x` (m) and
/// velocities `v` (m/s); the three slices are of one length `n > 0` and every spring's nodes
/// are clamped below it, as in the portable loop.
pub(super) fn accumulate(springs: &[Spring], x: &[Vec3], v: &[Vec3], force: &mut [Vec3]) {
    let n = x.len().min(v.len()).min(force.len());
    let Some(last) = n.checked_sub(1) else {
        return;
    };
    let (x, v, force) = (&x[..n], &v[..n], &mut force[..n]);
    let mut chunks = springs.chunks_exact(4);
    for group in &mut chunks {
        let mut ends = [(0usize, 0usize); 4];
        let (mut d, mut w) = ([[0.0f32; 4]; 3], [[0.0f32; 4]; 3]);
        let (mut rest, mut k, mut c) = ([0.0f32; 4], [0.0f32; 4], [0.0f32; 4]);
        for (lane, s) in group.iter().enumerate() {
            let (i, j) = ((s.i as usize).min(last), (s.j as usize).min(last));
            ends[lane] = (i, j);
            let (dx, dv) = (x[j] - x[i], v[j] - v[i]);
            // The separations in scalar: the same subtraction as the portable loop's.
            for (axis, (dd, ww)) in [(dx.x, dv.x), (dx.y, dv.y), (dx.z, dv.z)]
                .iter()
                .enumerate()
            {
                d[axis][lane] = *dd;
                w[axis][lane] = *ww;
            }
            rest[lane] = s.rest;
            k[lane] = s.k;
            c[lane] = s.c;
        }
        let f = forces(&d, &w, &rest, &k, &c);
        for (lane, (i, j)) in ends.iter().enumerate() {
            let f = Vec3::new(f[0][lane], f[1][lane], f[2][lane]);
            force[*i] += f;
            force[*j] -= f;
        }
    }
    super::portable::accumulate::<false>(chunks.remainder(), x, v, force);
}

/// The force vectors of four springs from their separations `d` (m), relative velocities `w`
/// (m/s), rest lengths (m), stiffnesses (N/m) and dampings (N s/m), component by component:
/// `Spring::force` in four lanes.
#[inline(always)]
fn forces(d: &[Lanes; 3], w: &[Lanes; 3], rest: &Lanes, k: &Lanes, c: &Lanes) -> [Lanes; 3] {
    // SAFETY: SSE is part of x86-64's baseline, so every intrinsic here is available; the
    // loads and stores read and write the four floats of arrays borrowed here.
    unsafe {
        let load = |a: &Lanes| _mm_loadu_ps(a.as_ptr());
        let (dx, dy, dz) = (load(&d[0]), load(&d[1]), load(&d[2]));
        let (wx, wy, wz) = (load(&w[0]), load(&w[1]), load(&w[2]));
        // l^2 = (dx dx + dy dy) + dz dz, as `Vec3::dot`.
        let l2 = _mm_add_ps(
            _mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)),
            _mm_mul_ps(dz, dz),
        );
        let l = _mm_sqrt_ps(l2);
        let inv = _mm_div_ps(_mm_set1_ps(1.0), _mm_add_ps(l, _mm_set1_ps(LENGTH_FLOOR)));
        let (nx, ny, nz) = (
            _mm_mul_ps(dx, inv),
            _mm_mul_ps(dy, inv),
            _mm_mul_ps(dz, inv),
        );
        let wn = _mm_add_ps(
            _mm_add_ps(_mm_mul_ps(wx, nx), _mm_mul_ps(wy, ny)),
            _mm_mul_ps(wz, nz),
        );
        let f = _mm_add_ps(
            _mm_mul_ps(load(k), _mm_sub_ps(l, load(rest))),
            _mm_mul_ps(load(c), wn),
        );
        let store = |v: __m128| {
            let mut out = [0.0f32; 4];
            _mm_storeu_ps(out.as_mut_ptr(), v);
            out
        };
        [
            store(_mm_mul_ps(nx, f)),
            store(_mm_mul_ps(ny, f)),
            store(_mm_mul_ps(nz, f)),
        ]
    }
}
