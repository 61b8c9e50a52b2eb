//! The block loop in Rust.

use crate::math::Vec3;
use crate::mesh::Mesh;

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
