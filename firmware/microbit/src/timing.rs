//! The meshes the microbit firmware counts: a chain, a strip, the golden square and the
//! golden liver box, 1.0 to 4.2 springs a node, so that a fit tells the per-spring and
//! per-node costs apart.

use springmesh::mesh::{MeshBuffer, SpringParams, SquareMesh};
use springmesh::{Error, Material, Vec3};
use springmesh_scenarios::fixed_golden::{SQUARE, TET};

/// The timing meshes, by name.
pub const NAMES: [&str; 4] = ["chain-50", "strip-25x2", "square-10x5", "box-3x2x2-six"];

/// The strip: 25 x 2 nodes, 1 cm apart.
const STRIP: SquareMesh = SquareMesh::uniform(
    25,
    2,
    0.01,
    0.05,
    SpringParams {
        stiffness: 200.0,
        damping: 0.05,
    },
);

/// Step (s) of mesh `k`.
pub const fn dt(k: usize) -> f32 {
    if k == 3 {
        5.0e-4
    } else {
        1.0e-4
    }
}

/// Builds timing mesh `k` into `b`, one end pinned.
pub fn build<const N: usize, const S: usize>(
    k: usize,
    b: &mut MeshBuffer<N, S>,
) -> Result<(), Error> {
    b.clear();
    match k {
        0 => {
            for i in 0..50u16 {
                b.add_node(Vec3::new(0.01 * i as f32, 0.0, 0.0), 0.001)?;
            }
            for i in 1..50u16 {
                b.add_spring(i - 1, i, 50.0, 0.05)?;
            }
            b.pin(0)
        }
        1 | 2 => {
            let m = if k == 1 { STRIP } else { SQUARE };
            m.build(b)?;
            m.pin_left_edge(b)
        }
        _ => {
            TET.build(&Material::LIVER, b)?;
            for j in 0..=TET.cells[1] {
                for l in 0..=TET.cells[2] {
                    b.pin(TET.node_at(0, j, l).ok_or(Error::IndexOutOfRange)?)?;
                }
            }
            Ok(())
        }
    }
}
