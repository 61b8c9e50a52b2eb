//! The spring loop in Rust.

use crate::math::Vec3;
use crate::spring::Spring;

/// Adds every spring-damper force into `force`, reading positions `x` (m) and velocities `v`
/// (m/s); with `REPULSIVE`, springs act only when compressed. Indices were checked when the
/// springs were added: clamping them to the last node (a no-op on any mesh) proves every index
/// in range to the compiler, so the loop has neither a panicking path nor a branch for them.
#[inline(always)]
pub(crate) fn accumulate<const REPULSIVE: bool>(
    springs: &[Spring],
    x: &[Vec3],
    v: &[Vec3],
    force: &mut [Vec3],
) {
    let n = x.len().min(v.len()).min(force.len());
    let Some(last) = n.checked_sub(1) else {
        return;
    };
    let (x, v, force) = (&x[..n], &v[..n], &mut force[..n]);
    for s in springs {
        let (i, j) = ((s.i as usize).min(last), (s.j as usize).min(last));
        let f = s.force::<REPULSIVE>(x[j] - x[i], v[j] - v[i]);
        force[i] += f;
        force[j] -= f;
    }
}

/// [`accumulate`] with each spring's length from its kept inverse length in `inv`, refined
/// and kept ([`lengths`](crate::lengths)).
#[inline(always)]
pub(crate) fn accumulate_refined<const REPULSIVE: bool>(
    springs: &[Spring],
    x: &[Vec3],
    v: &[Vec3],
    force: &mut [Vec3],
    inv: &mut [f32],
) {
    for (s, r) in springs.iter().zip(inv) {
        let (i, j) = (s.i as usize, s.j as usize);
        let (Some(xi), Some(xj), Some(vi), Some(vj)) = (x.get(i), x.get(j), v.get(i), v.get(j))
        else {
            continue;
        };
        let f = s.force_refined::<REPULSIVE>(*xj - *xi, *vj - *vi, r);
        if let Some(fi) = force.get_mut(i) {
            *fi += f;
        }
        if let Some(fj) = force.get_mut(j) {
            *fj -= f;
        }
    }
}
