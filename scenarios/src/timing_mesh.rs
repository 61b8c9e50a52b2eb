//! The square meshes the firmware times and sizes: 5 mm apart, 1 g a node.

use springmesh::mesh::{SpringParams, SquareMesh};

/// A `columns x rows` square mesh, 5 mm apart, 1 g a node.
pub const fn mesh(columns: u16, rows: u16) -> SquareMesh {
    SquareMesh::uniform(
        columns,
        rows,
        0.005,
        0.001 * (columns as f32) * (rows as f32),
        SpringParams {
            stiffness: 50.0,
            damping: 0.05,
        },
    )
}
