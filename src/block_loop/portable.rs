//! The block loop in Rust.

use super::{FLIP, PAIRS};
use crate::math::{sqrt, Vec3};
use crate::mesh::Mesh;
use crate::spring::MIN_LENGTH;
use crate::tetrahedron::Tetrahedron;
use crate::volume::{corners, gradients};

/// As [`super::add_springs`]; a node past `x` is taken at the origin, one past `nodes`
/// skipped.
pub(super) fn add_springs(
    mesh: &Mesh<'_>,
    x: &[Vec3],
    (hh, h): (f32, f32),
    (nodes, edges): (&mut [[f32; 6]], &mut [[f32; 9]]),
) {
    let (ordinary, _) = mesh.spring_runs();
    let repulsive_from = ordinary.len();
    for (k, (s, e)) in mesh.springs().iter().zip(edges).enumerate() {
        let xi = x.get(s.i as usize).copied().unwrap_or(Vec3::ZERO);
        let xj = x.get(s.j as usize).copied().unwrap_or(Vec3::ZERO);
        let d = xj - xi;
        let l2 = d.length_squared();
        let l = sqrt(l2);
        let inv_l = if l > MIN_LENGTH { 1.0 / l } else { 0.0 };
        let ratio = s.rest * inv_l;
        let lateral = if ratio < 1.0 { 1.0 - ratio } else { 0.0 };
        let on = if k < repulsive_from || l2 < s.rest * s.rest {
            1.0
        } else {
            0.0
        };
        let a = hh * s.k * lateral * on;
        let b = (hh * s.k * ratio + h * s.c) * on;
        let n = d * inv_l;
        let block = symmetric(n * b, n, a);
        for i in [s.i, s.j] {
            if let Some(nb) = nodes.get_mut(i as usize) {
                add_symmetric(nb, block);
            }
        }
        let [xx, yy, zz, xy, xz, yz] = block;
        *e = [-xx, -xy, -xz, -xy, -yy, -yz, -xz, -yz, -zz];
    }
}

/// As [`super::add_tetrahedron`]; a tetrahedron with a corner past `x`, and a corner or an
/// edge past the blocks, is skipped.
pub(super) fn add_tetrahedron(
    x: &[Vec3],
    (nodes, edges): (&mut [[f32; 6]], &mut [[f32; 9]]),
    t: &Tetrahedron,
    map: &[u16; 6],
    root: f32,
) {
    let Some(at) = corners(t, x) else {
        return;
    };
    let (_, g) = gradients(at);
    let w = g.map(|ga| ga * root);
    for (&i, wa) in t.nodes.iter().zip(&w) {
        if let Some(nb) = nodes.get_mut(i as usize) {
            add_symmetric(nb, symmetric(*wa, *wa, 0.0));
        }
    }
    for ((p, q), entry) in PAIRS.iter().zip(map) {
        let (first, second) = if entry & FLIP == 0 {
            (w[*p], w[*q])
        } else {
            (w[*q], w[*p])
        };
        if let Some(e) = edges.get_mut((entry & !FLIP) as usize) {
            add_outer(e, first, second);
        }
    }
}

/// As [`super::add_product`]; an edge whose node is past `p` or `q` is skipped.
pub(super) fn add_product(
    mesh: &Mesh<'_>,
    (nodes, edges): (&[[f32; 6]], &[[f32; 9]]),
    p: &[Vec3],
    q: &mut [Vec3],
) {
    for ((qi, pi), b) in q.iter_mut().zip(p).zip(nodes) {
        let [xx, yy, zz, xy, xz, yz] = *b;
        *qi += Vec3::new(
            xx * pi.x + xy * pi.y + xz * pi.z,
            xy * pi.x + yy * pi.y + yz * pi.z,
            xz * pi.x + yz * pi.y + zz * pi.z,
        );
    }
    for (s, e) in mesh.springs().iter().zip(edges) {
        let (i, j) = (s.i as usize, s.j as usize);
        let (Some(pi), Some(pj)) = (p.get(i).copied(), p.get(j).copied()) else {
            continue;
        };
        let [a, b, c, d, f, g, k, l, m] = *e;
        if let Some(qi) = q.get_mut(i) {
            *qi += Vec3::new(
                a * pj.x + b * pj.y + c * pj.z,
                d * pj.x + f * pj.y + g * pj.z,
                k * pj.x + l * pj.y + m * pj.z,
            );
        }
        if let Some(qj) = q.get_mut(j) {
            *qj += Vec3::new(
                a * pi.x + d * pi.y + k * pi.z,
                b * pi.x + f * pi.y + l * pi.z,
                c * pi.x + g * pi.y + m * pi.z,
            );
        }
    }
}

/// `e += u v^T`, row-major.
#[inline(always)]
fn add_outer(e: &mut [f32; 9], u: Vec3, v: Vec3) {
    e[0] += u.x * v.x;
    e[1] += u.x * v.y;
    e[2] += u.x * v.z;
    e[3] += u.y * v.x;
    e[4] += u.y * v.y;
    e[5] += u.y * v.z;
    e[6] += u.z * v.x;
    e[7] += u.z * v.y;
    e[8] += u.z * v.z;
}

/// `b += s`, both `xx yy zz xy xz yz`.
#[inline(always)]
fn add_symmetric(b: &mut [f32; 6], s: [f32; 6]) {
    b[0] += s[0];
    b[1] += s[1];
    b[2] += s[2];
    b[3] += s[3];
    b[4] += s[4];
    b[5] += s[5];
}

/// `u v^T + s I`, for `u` parallel to `v`, as `xx yy zz xy xz yz`.
#[inline(always)]
fn symmetric(u: Vec3, v: Vec3, s: f32) -> [f32; 6] {
    [
        u.x * v.x + s,
        u.y * v.y + s,
        u.z * v.z + s,
        u.x * v.y,
        u.x * v.z,
        u.y * v.z,
    ]
}
