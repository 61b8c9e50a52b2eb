//! The block loop in Rust.

use super::{add_symmetric, symmetric, FLIP, PAIRS};
use crate::math::Vec3;
use crate::mesh::Mesh;

/// As [`super::add_tetrahedron`]; a corner or an edge past the blocks is skipped.
pub(super) fn add_tetrahedron(
    (nodes, edges): (&mut [[f32; 6]], &mut [[f32; 9]]),
    corners: [u16; 4],
    map: &[u16; 6],
    w: &[Vec3; 4],
) {
    for (&i, wa) in corners.iter().zip(w) {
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
