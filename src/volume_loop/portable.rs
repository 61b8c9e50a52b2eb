//! The volume loop in Rust, in the assembly's order of operations (see the module above).

#![allow(unsafe_code)]

use crate::math::Vec3;
use crate::tetrahedron::Tetrahedron;
use crate::volume::VolumeTerm;

/// See [`accumulate`](super::accumulate); the same contract. Without `DAMPED`, `v` is not
/// read.
pub(super) unsafe fn accumulate<const DAMPED: bool>(
    tets: &[Tetrahedron],
    terms: &[VolumeTerm],
    x: &[Vec3],
    v: &[Vec3],
    f: &mut [Vec3],
) {
    for (t, term) in tets.iter().zip(terms) {
        let [a, b, c, d] = t.nodes.map(usize::from);
        // SAFETY: the caller's bounds.
        let (x0, x1, x2, x3) = unsafe {
            (
                *x.get_unchecked(a),
                *x.get_unchecked(b),
                *x.get_unchecked(c),
                *x.get_unchecked(d),
            )
        };
        let (e1, e2, e3) = (x1 - x0, x2 - x0, x3 - x0);
        let g1 = e2.cross(e3);
        let g2 = e3.cross(e1);
        let g3 = e1.cross(e2);
        let sum = g1 + g2 + g3;
        let rest = t.rest_volume;
        // D - D0 = e1 . g1 - 6 V0, one running sum from -6 V0.
        let mut excess = -6.0 * rest;
        excess += e1.x * g1.x;
        excess += e1.y * g1.y;
        excess += e1.z * g1.z;
        let stretch = term.stiffness * excess;
        let numerator = if DAMPED {
            // SAFETY: the caller's bounds.
            let (v0, v1, v2, v3) = unsafe {
                (
                    *v.get_unchecked(a),
                    *v.get_unchecked(b),
                    *v.get_unchecked(c),
                    *v.get_unchecked(d),
                )
            };
            let mut rate = g1.x * v1.x;
            rate += g1.y * v1.y;
            rate += g1.z * v1.z;
            rate += g2.x * v2.x;
            rate += g2.y * v2.y;
            rate += g2.z * v2.z;
            rate += g3.x * v3.x;
            rate += g3.y * v3.y;
            rate += g3.z * v3.z;
            rate -= sum.x * v0.x;
            rate -= sum.y * v0.y;
            rate -= sum.z * v0.z;
            stretch + term.damping * rate
        } else {
            stretch
        };
        let s = numerator / (36.0 * rest);
        // SAFETY: the caller's bounds; the four are distinct in a valid tetrahedron, and if
        // not, the writes are still sequential.
        unsafe {
            let f0 = f.get_unchecked_mut(a);
            *f0 = f0.mul_add(sum, s);
            let f1 = f.get_unchecked_mut(b);
            *f1 -= g1 * s;
            let f2 = f.get_unchecked_mut(c);
            *f2 -= g2 * s;
            let f3 = f.get_unchecked_mut(d);
            *f3 -= g3 * s;
        }
    }
}
