//! The plain C steps of `springmesh-scenarios`'s `c/step.c`, which `benches/c_loop.rs` times
//! the kernel against: semi-implicit Euler and position Verlet, the same physics in the same
//! order, without the kernel's checks.

use crate::c_ffi::{c_position_verlet, c_semi_implicit_euler, CStepFn};
use springmesh::{Mesh, Vec3};

/// Which C step.
#[derive(Clone, Copy, Debug)]
pub enum CStep {
    /// `c_semi_implicit_euler`.
    SemiImplicitEuler,
    /// `c_position_verlet`.
    PositionVerlet,
}

/// A state for the C steps: positions (m), velocities (m/s), forces (N).
#[derive(Clone)]
pub struct Plain {
    /// Positions (m).
    pub x: Vec<Vec3>,
    /// Velocities (m/s).
    pub v: Vec<Vec3>,
    /// Forces (N), scratch.
    pub f: Vec<Vec3>,
}

impl Plain {
    /// A copy of `x` and `v`.
    pub fn new(x: &[Vec3], v: &[Vec3]) -> Self {
        Plain {
            x: x.to_vec(),
            v: v.to_vec(),
            f: vec![Vec3::ZERO; x.len()],
        }
    }
}

/// One C step of `state` on `mesh` under gravity `g` (m/s^2), at `dt` (s).
///
/// # Panics
/// When `state` does not hold the mesh's node count.
pub fn step(which: CStep, mesh: &Mesh<'_>, state: &mut Plain, g: Vec3, dt: f32) {
    let n = mesh.node_count();
    assert!(state.x.len() == n && state.v.len() == n && state.f.len() == n);
    let s = mesh.springs();
    let c: CStepFn = match which {
        CStep::SemiImplicitEuler => c_semi_implicit_euler,
        CStep::PositionVerlet => c_position_verlet,
    };
    // SAFETY: every array holds `n` elements (asserted; masses and inverse masses are the
    // mesh's), every spring's nodes are below `n` (the mesh's invariant), and `Spring` and
    // `Vec3` are `repr(C)` as `c/step.c` declares them.
    unsafe {
        c(
            s.as_ptr(),
            s.len(),
            state.x.as_mut_ptr(),
            state.v.as_mut_ptr(),
            state.f.as_mut_ptr(),
            mesh.masses().as_ptr(),
            mesh.inverse_masses().as_ptr(),
            n,
            g,
            dt,
        )
    }
}
