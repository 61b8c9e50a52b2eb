//! The node loops in Rust; every slice is as long as the others.

use crate::math::Vec3;

/// The components of `v`, in order.
#[allow(unsafe_code)]
fn flat(v: &[Vec3]) -> &[f32] {
    // SAFETY: `Vec3` is `repr(C)`, three `f32` and no padding (size 12, align 4, asserted
    // below), so `len` of them are `3 len` f32 in the same memory, borrowed as long.
    unsafe { core::slice::from_raw_parts(v.as_ptr().cast::<f32>(), 3 * v.len()) }
}

/// [`flat`], mutable.
#[allow(unsafe_code)]
fn flat_mut(v: &mut [Vec3]) -> &mut [f32] {
    // SAFETY: as `flat`, the borrow exclusive as `v`'s.
    unsafe { core::slice::from_raw_parts_mut(v.as_mut_ptr().cast::<f32>(), 3 * v.len()) }
}

const _: () = assert!(
    core::mem::size_of::<Vec3>() == 12 && core::mem::align_of::<Vec3>() == 4,
    "Vec3 is three packed f32"
);

pub(super) fn weights(f: &mut [Vec3], m: &[f32], g: Vec3) {
    for (f, m) in f.iter_mut().zip(m) {
        *f = g * *m;
    }
}

/// Whether `|x|^2 + |v|^2` is finite. The loops AND these instead of summing the squares, as
/// the chip's loops do: a one-cycle dependency from node to node instead of a four-cycle add
/// (3% of a step on x86-64), and the same verdict (the sum is finite exactly when every term is,
/// unless it overflows, which `State::finish` then rescans).
fn finite(x: Vec3, v: Vec3) -> bool {
    x.length_squared() + v.length_squared() < f32::INFINITY
}

/// The divergence sum the callers expect: 0 when every node was finite, else infinity.
fn verdict(ok: bool) -> f32 {
    if ok {
        0.0
    } else {
        f32::INFINITY
    }
}

pub(super) fn update<const KICK_FIRST: bool, const FEWEST_CYCLES: bool>(
    x: &mut [Vec3],
    v: &mut [Vec3],
    f: &[Vec3],
    w: &[f32],
    a: f32,
    b: f32,
) -> f32 {
    let mut ok = true;
    for (((x, v), f), w) in x.iter_mut().zip(v.iter_mut()).zip(f).zip(w) {
        if KICK_FIRST {
            *v = v.mul_add(*f, *w * a);
            *x = x.mul_add(*v, b);
        } else {
            *x = x.mul_add(*v, b);
            *v = v.mul_add(*f, *w * a);
        }
        ok &= finite(*x, *v);
    }
    verdict(ok)
}

pub(super) fn drift_weights(
    x: &mut [Vec3],
    v: &[Vec3],
    f: &mut [Vec3],
    m: &[f32],
    h: f32,
    g: Vec3,
) {
    // Two passes, the drift over the components as one flat array: the compiler vectorises
    // that (a loop over 12-byte structs it does not), as gcc does the C loop's.
    for (x, v) in flat_mut(x).iter_mut().zip(flat(v)) {
        *x += *v * h;
    }
    weights(f, m, g);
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
    let mut ok = true;
    for ((((x, v), f), w), d) in x.iter_mut().zip(v.iter_mut()).zip(f).zip(w).zip(d) {
        let a = *f * *w;
        *d = d.mul_add(a, dt2);
        *x += *d;
        *v = (*d * inv_dt).mul_add(a, 0.5 * dt);
        ok &= finite(*x, *v);
    }
    verdict(ok)
}

pub(super) fn step_back(d: &mut [Vec3], v: &[Vec3], f: &[Vec3], w: &[f32], dt: f32) {
    let back = -0.5 * (dt * dt);
    for (((d, v), f), w) in d.iter_mut().zip(v).zip(f).zip(w) {
        *d = (*v * dt).mul_add(*f * *w, back);
    }
}
