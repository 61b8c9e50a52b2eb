//! The conjugate-gradient loops in Rust.

use crate::math::Vec3;

/// As [`super::dot`], on slices of one length.
pub(super) fn dot(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter().zip(b).map(|(a, b)| a.dot(*b)).sum()
}

/// As [`super::update`], on slices of one length.
pub(super) fn update(
    (u, r): (&mut [Vec3], &mut [Vec3]),
    (p, q): (&[Vec3], &[Vec3]),
    inverse: &[f32],
    alpha: f32,
) -> f32 {
    let mut rz = 0.0;
    for (((u, r), (p, q)), i) in u.iter_mut().zip(r).zip(p.iter().zip(q)).zip(inverse) {
        *u = u.mul_add(*p, alpha);
        *r = r.mul_add(*q, -alpha);
        rz += r.length_squared() * *i;
    }
    rz
}

/// As [`super::direction`], on slices of one length.
pub(super) fn direction(p: &mut [Vec3], r: &[Vec3], inverse: &[f32], beta: f32, live: f32) {
    for ((p, r), i) in p.iter_mut().zip(r).zip(inverse) {
        *p = (*r * *i).mul_add(*p, beta) * live;
    }
}
