//! The fixed-point golden scenarios, shared by the host test and the microbit firmware: the
//! golden
//! square and tetrahedral meshes of `golden.rs` (their steps too) converted to fixed point, stepped [`STEPS`] times by each fixed-point
//! integrator, and the bits of every position and half-step displacement hashed. Integer
//! arithmetic is the same everywhere, so the host and a Cortex-M0 must agree to the bit.
//! Core only: no `std`, no allocation.

use springmesh::fixed::{FixedBuffer, FixedForce, FixedState, Method};
use springmesh::mesh::MeshBuffer;
use springmesh::{Error, Vec3};

/// Steps per scenario.
pub const STEPS: usize = 100;
/// The fixed-point integrators, by name (rows `hash fixed_square NAME`, `hash fixed_tet NAME`).
pub const METHODS: [(&str, Method); 2] = [
    ("semi_implicit_euler", Method::SemiImplicitEuler),
    ("position_verlet", Method::PositionVerlet),
];

pub use crate::golden::{SQUARE, SQUARE_DT, TET, TET_DT};

/// Nodes the scenarios' storage holds.
pub const NODES: usize = 50;
/// Springs the scenarios' storage holds.
pub const SPRINGS: usize = 160;

/// A fixed-point scenario's storage: the f32 mesh it is converted from, the converted tables
/// and the state (`const`, for a `static`).
pub struct FixedScenario {
    /// The f32 mesh, built at run time.
    pub buffer: MeshBuffer<NODES, SPRINGS>,
    /// The converted tables.
    pub fixed: FixedBuffer<NODES, SPRINGS>,
    /// The state.
    pub state: FixedState<NODES, SPRINGS>,
}

impl Default for FixedScenario {
    fn default() -> Self {
        Self::new()
    }
}

impl FixedScenario {
    /// Empty storage.
    pub const fn new() -> Self {
        FixedScenario {
            buffer: MeshBuffer::new(),
            fixed: FixedBuffer::new(),
            state: FixedState::new(),
        }
    }

    /// Converts the built mesh for `dt` under gravity `g`, resets the state, steps `method`
    /// [`STEPS`] times with the point force `push`, and returns the hash.
    fn run(&mut self, dt: f32, g: Vec3, push: FixedPush, method: Method) -> Result<u64, Error> {
        self.fixed.convert(&self.buffer.mesh(), dt, g)?;
        let mesh = self.fixed.mesh();
        self.state.reset(&mesh)?;
        let force = mesh
            .force(push.newtons)
            .ok_or(Error::OutOfRange(springmesh::Param::Force))?;
        let mut f = [0; 3];
        if let Some(c) = f.get_mut(push.axis) {
            *c = force;
        }
        let loads = [FixedForce {
            node: push.node,
            force: f,
        }];
        for _ in 0..STEPS {
            method.step(&mesh, &loads, &mut self.state)?;
        }
        Ok(hash(&self.state))
    }
}

/// A point force along one axis.
#[derive(Clone, Copy)]
struct FixedPush {
    node: u16,
    axis: usize,
    newtons: f32,
}

/// FNV-1a over the bits of every position and half-step displacement.
pub fn hash(s: &FixedState<NODES, SPRINGS>) -> u64 {
    let words = (0..s.node_count() as u16).flat_map(|i| {
        let (x, h) = (s.fixed_position(i), s.fixed_half_step(i));
        [x[0], x[1], x[2], h[0], h[1], h[2]].map(|v| v as u32)
    });
    crate::golden::fnv1a(words)
}

/// The square scenario's hash under `method`.
pub fn square(sc: &mut FixedScenario, method: Method) -> Result<u64, Error> {
    sc.buffer.clear();
    SQUARE.build(&mut sc.buffer)?;
    SQUARE.pin_left_edge(&mut sc.buffer)?;
    let middle = SQUARE.middle().ok_or(Error::IndexOutOfRange)?;
    let push = FixedPush {
        node: middle,
        axis: 1,
        newtons: -0.5,
    };
    sc.run(SQUARE_DT, Vec3::new(0.0, -9.81, 0.0), push, method)
}

/// The tetrahedral scenario's hash under `method`.
pub fn tet(sc: &mut FixedScenario, method: Method) -> Result<u64, Error> {
    crate::golden::build_tet(&mut sc.buffer)?;
    let corner = TET.node_at(3, 2, 2).ok_or(Error::IndexOutOfRange)?;
    let push = FixedPush {
        node: corner,
        axis: 1,
        newtons: -0.01,
    };
    sc.run(TET_DT, Vec3::new(0.0, -9.81, 0.0), push, method)
}
