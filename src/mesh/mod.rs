//! Meshes: the read-only [`Mesh`] every step borrows, the [`MeshBuffer`] a mesh is built into
//! at run time, the builders that fill it (the square mesh of the paper's experiments, box
//! lattices of tetrahedra, tetrahedral meshes from tables), and [`BakedMesh`], tables baked
//! ahead of time and lent straight from flash.
//!
//! Builders check every input and the capacity before they write anything, so a refused build
//! leaves the buffer as it was.

pub mod baked;
pub mod buffer;
pub mod square;
pub mod tetra;
pub mod view;

pub use baked::BakedMesh;
pub use buffer::MeshBuffer;
pub use square::{SpringKinds, SpringParams, SquareMesh};
pub use tetra::{IndexedTetMesh, Split, TetBox, TetMesh, TetSource};
pub use view::Mesh;
