//! The tetrahedron element: signed volume, quality, equivalent edge length, and the volume
//! term that gives a mesh its Poisson's ratio.

use crate::math::{cbrt, Vec3};

/// Below this quality (volume over that of the regular tetrahedron with the same RMS edge) a
/// tetrahedron is degenerate: a sliver whose Lloyd stiffness and lumped mass mean nothing.
pub const MIN_QUALITY: f32 = 1.0e-3;

/// A tetrahedron kept in a model: four node indices, positively oriented, and its rest
/// volume. 12 bytes; a volume term, where a mesh has them, is kept beside it
/// ([`VolumeTerm`](crate::volume::VolumeTerm)).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[repr(C)]
pub struct Tetrahedron {
    pub(crate) nodes: [u16; 4],
    /// Rest volume (m^3).
    pub(crate) rest_volume: f32,
}

impl Tetrahedron {
    /// A tetrahedron from its nodes (positively oriented) and rest volume (m^3), for baked
    /// tables; checked by [`BakedMesh::mesh`](crate::mesh::BakedMesh::mesh).
    pub const fn new(nodes: [u16; 4], rest_volume: f32) -> Self {
        Tetrahedron { nodes, rest_volume }
    }

    /// Node indices, ordered so that the signed volume is positive.
    pub fn nodes(&self) -> [u16; 4] {
        self.nodes
    }
    /// Rest volume (m^3).
    pub fn rest_volume(&self) -> f32 {
        self.rest_volume
    }
}

/// Signed volume (m^3) `det[x1 - x0, x2 - x0, x3 - x0] / 6`; positive when `x3` is on the side
/// of the face `(x0, x1, x2)` that its right-handed normal points to (the paper's §III.1.1).
pub fn signed_volume(x: [Vec3; 4]) -> f32 {
    let (a, b, c) = (x[1] - x[0], x[2] - x[0], x[3] - x[0]);
    a.cross(b).dot(c) / 6.0
}

/// Volume over the volume of the regular tetrahedron whose edge is the RMS edge of `x`:
/// 1 for a regular tetrahedron, 0 for a flat one, negative when inverted.
pub fn quality(x: [Vec3; 4]) -> f32 {
    let at = |i: usize| x.get(i).copied().unwrap_or(Vec3::ZERO);
    let mut sum = 0.0;
    for (i, j) in EDGES {
        sum += (at(j) - at(i)).length_squared();
    }
    let l2 = sum / 6.0;
    let regular = l2 * crate::math::sqrt(l2) / (6.0 * core::f32::consts::SQRT_2);
    if regular > 0.0 {
        signed_volume(x) / regular
    } else {
        0.0
    }
}

/// Edge of the regular tetrahedron of volume `v` (m^3): `l = (6 sqrt 2 v)^(1/3)` (m), the
/// length Lloyd's stiffness rule scales by (the paper's §III.1.1; Lloyd, Szekely and Harders
/// 2007).
pub fn equivalent_edge(v: f32) -> f32 {
    cbrt(6.0 * core::f32::consts::SQRT_2 * v)
}

/// The six edges of a tetrahedron as pairs of its local node numbers.
pub const EDGES: [(usize, usize); 6] = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
