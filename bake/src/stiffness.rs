//! A mesh's linear stiffness at rest, in f64, independent of the kernel: the operator of the
//! static solve and of the volume terms' homogenization.

// Dense 3 x 3 blocks read best by index.
#![allow(clippy::needless_range_loop)]

use springmesh::mesh::Mesh;
use springmesh::Model;

/// A tetrahedron's nodes, `1 / V0` (1/m^3), `dV/dx` (m^2) and volume stiffness `k_v` (Pa).
type Volume = ([usize; 4], f64, [[f64; 3]; 4], f64);

/// A mesh's linear stiffness at rest: its springs (`k n n^T` blocks) and its tetrahedra's
/// volume terms (`(k_v / V0) dV dV^T`, the gradient of the volume found here in f64 from the
/// rest positions).
pub struct Stiffness {
    springs: Vec<(usize, usize, f64, [f64; 3])>,
    tets: Vec<Volume>,
    /// Nodes.
    pub n: usize,
}

impl Stiffness {
    /// The stiffness of `m` at its rest positions.
    pub fn new<const N: usize, const S: usize, const T: usize>(m: &Model<N, S, T>) -> Stiffness {
        Self::of_mesh(&m.mesh())
    }

    /// The stiffness of `mesh` at its rest positions.
    pub fn of_mesh(m: &Mesh<'_>) -> Stiffness {
        let rest = m.rest_positions();
        let p = |i: usize| {
            let v = rest[i];
            [v.x as f64, v.y as f64, v.z as f64]
        };
        let springs = m
            .springs()
            .iter()
            .map(|s| {
                let (i, j) = (s.i() as usize, s.j() as usize);
                let (a, b) = (p(i), p(j));
                let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
                let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                (i, j, s.stiffness() as f64, d.map(|x| x / l))
            })
            .collect();
        let terms = m.volume_terms();
        let tets = m
            .tetrahedra()
            .iter()
            .enumerate()
            .map(|(k, t)| {
                let nodes = t.nodes().map(|i| i as usize);
                let x = nodes.map(p);
                let e = [1, 2, 3].map(|a| [0, 1, 2].map(|c| x[a][c] - x[0][c]));
                let cross = |a: [f64; 3], b: [f64; 3]| {
                    [
                        a[1] * b[2] - a[2] * b[1],
                        a[2] * b[0] - a[0] * b[2],
                        a[0] * b[1] - a[1] * b[0],
                    ]
                };
                let g1 = cross(e[1], e[2]).map(|v| v / 6.0);
                let g2 = cross(e[2], e[0]).map(|v| v / 6.0);
                let g3 = cross(e[0], e[1]).map(|v| v / 6.0);
                let g0 = [0, 1, 2].map(|c| -(g1[c] + g2[c] + g3[c]));
                let v0: f64 = (0..3).map(|c| e[0][c] * g1[c]).sum();
                (
                    nodes,
                    1.0 / v0,
                    [g0, g1, g2, g3],
                    terms.get(k).map_or(0.0, |v| v.stiffness as f64),
                )
            })
            .collect();
        Stiffness {
            springs,
            tets,
            n: rest.len(),
        }
    }

    /// The mesh's volume (m^3): its tetrahedra's.
    pub fn volume(&self) -> f64 {
        self.tets.iter().map(|t| 1.0 / t.1).sum()
    }

    /// `K u` (N, `u` in m), with every volume term's stiffness times `factor` (1 for the
    /// mesh's own).
    pub fn apply(&self, factor: f64, u: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; self.n];
        for &(i, j, k, nv) in &self.springs {
            let du: f64 = (0..3).map(|a| (u[j][a] - u[i][a]) * nv[a]).sum();
            for a in 0..3 {
                out[i][a] -= k * du * nv[a];
                out[j][a] += k * du * nv[a];
            }
        }
        for (nodes, inv_v0, g, own) in &self.tets {
            let k_v = factor * own;
            if k_v == 0.0 {
                continue;
            }
            let gu: f64 = (0..4)
                .map(|a| (0..3).map(|c| g[a][c] * u[nodes[a]][c]).sum::<f64>())
                .sum();
            for a in 0..4 {
                for c in 0..3 {
                    out[nodes[a]][c] += k_v * inv_v0 * gu * g[a][c];
                }
            }
        }
        out
    }
}
