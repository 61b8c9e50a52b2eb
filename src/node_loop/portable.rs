//! The node loops in Rust; every slice is as long as the others.

use crate::math::Vec3;

pub(super) fn weights(f: &mut [Vec3], m: &[f32], g: Vec3) {
    for (f, m) in f.iter_mut().zip(m) {
        *f = g * *m;
    }
}

fn squares(x: Vec3, v: Vec3) -> f32 {
    x.length_squared() + v.length_squared()
}

pub(super) fn update<const KICK_FIRST: bool, const FEWEST_CYCLES: bool>(
    x: &mut [Vec3],
    v: &mut [Vec3],
    f: &[Vec3],
    w: &[f32],
    a: f32,
    b: f32,
) -> f32 {
    let mut sum = 0.0;
    for (((x, v), f), w) in x.iter_mut().zip(v.iter_mut()).zip(f).zip(w) {
        if KICK_FIRST {
            *v = v.mul_add(*f, *w * a);
            *x = x.mul_add(*v, b);
        } else {
            *x = x.mul_add(*v, b);
            *v = v.mul_add(*f, *w * a);
        }
        sum += squares(*x, *v);
    }
    sum
}

pub(super) fn drift_weights(
    x: &mut [Vec3],
    v: &[Vec3],
    f: &mut [Vec3],
    m: &[f32],
    h: f32,
    g: Vec3,
) {
    for (((x, v), f), m) in x.iter_mut().zip(v).zip(f.iter_mut()).zip(m) {
        *x = x.mul_add(*v, h);
        *f = g * *m;
    }
}

pub(super) fn scale(out: &mut [Vec3], d: &[Vec3], s: f32) {
    for (o, d) in out.iter_mut().zip(d) {
        *o = *d * s;
    }
}

pub(super) fn stormer(
    x: &mut [Vec3],
    v: &mut [Vec3],
    f: &[Vec3],
    w: &[f32],
    d: &mut [Vec3],
    dt: f32,
) -> f32 {
    let (dt2, inv_dt) = (dt * dt, 1.0 / dt);
    let mut sum = 0.0;
    for ((((x, v), f), w), d) in x.iter_mut().zip(v.iter_mut()).zip(f).zip(w).zip(d) {
        let a = *f * *w;
        *d = d.mul_add(a, dt2);
        *x += *d;
        *v = (*d * inv_dt).mul_add(a, 0.5 * dt);
        sum += squares(*x, *v);
    }
    sum
}

pub(super) fn step_back(d: &mut [Vec3], v: &[Vec3], f: &[Vec3], w: &[f32], dt: f32) {
    let back = -0.5 * (dt * dt);
    for (((d, v), f), w) in d.iter_mut().zip(v).zip(f).zip(w) {
        *d = (*v * dt).mul_add(*f * *w, back);
    }
}
