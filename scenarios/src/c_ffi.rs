//! The C ABI of `c/step.c` (compiled by `build.rs` with the `c-step` feature), declared once
//! for the host bench and the mps2-an386 firmware: core only.

use springmesh::{Spring, Vec3};

/// The signature every C step has: springs and their count, positions (m), velocities (m/s),
/// forces (N, scratch), masses (kg), inverse masses (1/kg), the node count, gravity (m/s^2)
/// and the step (s).
pub type CStepFn = unsafe extern "C" fn(
    *const Spring,
    usize,
    *mut Vec3,
    *mut Vec3,
    *mut Vec3,
    *const f32,
    *const f32,
    usize,
    Vec3,
    f32,
);

extern "C" {
    /// Semi-implicit Euler, as `springmesh::SemiImplicitEuler` under gravity alone.
    pub fn c_semi_implicit_euler(
        s: *const Spring,
        springs: usize,
        x: *mut Vec3,
        v: *mut Vec3,
        f: *mut Vec3,
        m: *const f32,
        w: *const f32,
        nodes: usize,
        g: Vec3,
        dt: f32,
    );
    /// Position Verlet, as `springmesh::PositionVerlet` under gravity alone.
    pub fn c_position_verlet(
        s: *const Spring,
        springs: usize,
        x: *mut Vec3,
        v: *mut Vec3,
        f: *mut Vec3,
        m: *const f32,
        w: *const f32,
        nodes: usize,
        g: Vec3,
        dt: f32,
    );
}

/// The compiler and flags `build.rs` compiled `c/step.c` with, printed beside the figures.
pub const C_FLAGS: &str = env!("SPRINGMESH_C_FLAGS");
