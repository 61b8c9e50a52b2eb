//! The plain C steps of `springmesh-scenarios`'s `c/step.c` (compiled by its `build.rs` with
//! arm-none-eabi-gcc -O3 for the Cortex-M4F), counted beside the kernel's: the same physics in the same order, without the kernel's
//! checks.

use springmesh::mesh::Mesh;
use springmesh::Vec3;
use springmesh_scenarios::c_ffi::CStepFn;

/// Positions (m), velocities (m/s) and forces (N) of up to `N` nodes, for the C step.
pub struct Plain<const N: usize> {
    pub x: [Vec3; N],
    pub v: [Vec3; N],
    f: [Vec3; N],
}

impl<const N: usize> Plain<N> {
    pub const fn new() -> Self {
        Plain {
            x: [Vec3::ZERO; N],
            v: [Vec3::ZERO; N],
            f: [Vec3::ZERO; N],
        }
    }

    /// One step of `c` (`c_semi_implicit_euler` or `c_position_verlet`) of the first
    /// `mesh.node_count()` nodes, under no loads; nothing when the mesh has more than `N`
    /// nodes.
    pub fn step(&mut self, c: CStepFn, mesh: &Mesh<'_>, dt: f32) {
        let n = mesh.node_count();
        if n > N {
            return;
        }
        let s = mesh.springs();
        // SAFETY: every array holds at least `n` elements, every spring's nodes are below `n`
        // (the mesh's invariant), and `Spring` and `Vec3` are `repr(C)` as the C declares.
        unsafe {
            c(
                s.as_ptr(),
                s.len(),
                self.x.as_mut_ptr(),
                self.v.as_mut_ptr(),
                self.f.as_mut_ptr(),
                mesh.masses().as_ptr(),
                mesh.inverse_masses().as_ptr(),
                n,
                Vec3::ZERO,
                dt,
            )
        }
    }
}
