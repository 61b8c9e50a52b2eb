//! The meshes the firmware times: squares, a strip, a chain and tetrahedral boxes, so that the
//! per-spring and per-node costs can be told apart by a fit (their springs per node run from
//! 1.0 to 5.3).

use crate::golden::Scenario;
use crate::timing_mesh::mesh;
use springmesh::mesh::{MeshBuffer, Split, TetBox};
use springmesh::{Error, Material, Vec3};

/// The tetrahedral box of the speed issue: 288 nodes, 1,527 springs.
pub const BOX: TetBox = TetBox::new([7, 5, 5], 0.01, Split::Six);
/// A smaller box of the other split: 125 nodes, 540 springs.
pub const SMALL_BOX: TetBox = TetBox::new([4, 4, 4], 0.01, Split::Five);
/// Nodes of the chain.
pub const CHAIN: u16 = 400;

/// The timing meshes, by name.
pub const NAMES: [&str; 6] = [
    "chain-400",
    "strip-100x2",
    "square-10x5",
    "square-40x20",
    "box-4x4x4-five",
    "box-7x5x5-six",
];

/// Time step (s) the timing runs use on mesh `k`: stable for every explicit integrator.
pub const fn dt(k: usize) -> f32 {
    if k >= 4 {
        2.0e-5
    } else {
        1.0e-4
    }
}

/// Builds timing mesh `k` (its boxes in `material`) into `b` with one end pinned; returns the
/// node a point force pushes. Not inlined: the box builder's frame stays its own.
#[inline(never)]
pub fn build<const N: usize, const S: usize, const T: usize>(
    k: usize,
    material: &Material,
    b: &mut MeshBuffer<N, S, T>,
) -> Result<u16, Error> {
    b.clear();
    match k {
        0 => {
            for i in 0..CHAIN {
                b.add_node(Vec3::new(0.005 * i as f32, 0.0, 0.0), 0.001)?;
            }
            for i in 1..CHAIN {
                b.add_spring(i - 1, i, 50.0, 0.05)?;
            }
            b.pin(0)?;
            Ok(CHAIN - 1)
        }
        1..=3 => {
            let m = match k {
                1 => mesh(100, 2),
                2 => mesh(10, 5),
                _ => mesh(40, 20),
            };
            m.build(b)?;
            m.pin_left_edge(b)?;
            m.middle().ok_or(Error::IndexOutOfRange)
        }
        _ => {
            let t = if k == 4 { SMALL_BOX } else { BOX };
            t.build(material, b)?;
            for j in 0..=t.cells[1] {
                for l in 0..=t.cells[2] {
                    b.pin(t.node_at(0, j, l).ok_or(Error::IndexOutOfRange)?)?;
                }
            }
            t.node_at(t.cells[0], t.cells[1], t.cells[2])
                .ok_or(Error::IndexOutOfRange)
        }
    }
}

/// Sets `sc` up on timing mesh `k` (its boxes in `material`): the mesh built, 0.1 N pushing
/// its far node down, the state at rest on it. Every count of a timing step starts here.
pub fn set_up<const N: usize, const S: usize, const T: usize>(
    k: usize,
    material: &Material,
    sc: &mut Scenario<N, S, T>,
) -> Result<(), Error> {
    sc.loads.clear_forces();
    let node = build(k, material, &mut sc.buffer)?;
    sc.loads.set_force(node, Vec3::new(0.0, -0.1, 0.0))?;
    sc.state.reset(&sc.buffer.mesh())
}
