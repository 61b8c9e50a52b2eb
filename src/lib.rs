//! # springmesh
//!
//! A `#![no_std]`, allocation-free, fixed-step mass-spring kernel for soft-tissue simulation in
//! haptic controller firmware (Cortex-M4F class and up; [`fixed`] for cores without an FPU).
//! It implements "Deformation Exploration in Mass Spring Model using Euler and Verlet
//! Integration Methods" (IJEAT 2019).
//!
//! ## The data, split by how often it changes
//!
//! A simulation is three things, kept apart so that each can live where it belongs on a chip:
//! - the [`Mesh`]: rest positions, masses, springs, tetrahedra. It never changes while the
//!   simulation steps, so the integrators only borrow it: from `static` tables in flash (a
//!   [`BakedMesh`](mesh::BakedMesh), never copied to RAM) or from a
//!   [`MeshBuffer`](mesh::MeshBuffer) the caller owns and builds into at run time;
//! - the [`State`]: positions, velocities and the force scratch, 36 bytes a node, the only
//!   thing a step writes;
//! - the loads: gravity and point forces, written by the application each tick
//!   ([`Loads`]), and the coupling forces of a haptic [`Probe`], which keeps them in its own
//!   buffer. A step reads any [`Load`], or two at once as a pair.
//!
//! So a step is `integrator.step(&mesh, &(&loads, &probe), &mut state, dt)`, and so are the
//! stability bounds and the probe's set-up: they read the mesh and write only the state. The
//! borrowed mesh follows smoltcp's borrowed storage (the caller decides where memory lives),
//! and the mesh/state split Box2D's split of cold body data from hot. Every type that holds
//! arrays has a `const fn new`, so it can sit in a `static` and never pass through the stack.
//! [`Model`] owns all three parts in one value, for host programs and tests.
//!
//! ```
//! use springmesh::mesh::{MeshBuffer, SquareMesh, SpringParams};
//! use springmesh::{Integrator, Loads, PositionVerlet, State, Vec3};
//! const MESH: SquareMesh = SquareMesh::uniform(8, 8, 0.01, 0.064, SpringParams { stiffness: 40.0, damping: 0.02 });
//! // In firmware these are `static`s (see firmware/mps2-an386).
//! let mut buffer: MeshBuffer<{ MESH.node_count() }, { MESH.spring_count() }> = MeshBuffer::new();
//! let mut state: State<{ MESH.node_count() }> = State::new();
//! let mut loads: Loads<1> = Loads::new();
//! MESH.build(&mut buffer)?;
//! MESH.pin_left_edge(&mut buffer)?;
//! let mesh = buffer.mesh();
//! state.reset(&mesh)?;
//! loads.set_force(MESH.middle().unwrap(), Vec3::new(0.0, -0.5, 0.0))?;
//! for _ in 0..1000 {
//!     PositionVerlet.step(&mesh, &loads, &mut state, 1.0e-3)?;
//! }
//! assert!(state.max_displacement(&mesh) > 0.0);
//! # Ok::<(), springmesh::Error>(())
//! ```
//!
//! ## The modules, in the order data flows through them
//! - [`error`]: the one [`Error`] enum. Bad input is refused before anything changes;
//!   divergence is detected after a step.
//! - [`math`]: [`Vec3`] and the square-root backend (`VSQRT.F32`, `libm` or `micromath`).
//! - [`spring`]: the spring-damper force and its Jacobian; the spring loop that adds it into
//!   every node (Thumb-2 assembly on hard-float Cortex-M, Rust elsewhere).
//! - [`tetrahedron`]: the tetrahedron element: volume, quality, equivalent edge.
//! - [`volume`]: the volume term of a tetrahedron, which gives a mesh its Poisson's ratio.
//! - [`material`]: tissue materials: lumped masses, Lloyd stiffness, damping rules, presets.
//! - [`mesh`]: the [`Mesh`] view, the [`MeshBuffer`](mesh::MeshBuffer), the builders (the
//!   square mesh of the paper's experiments, box lattices of tetrahedra, tetrahedral meshes from
//!   tables) and baked tables.
//! - [`state`]: the [`State`] a step advances, and the energies and displacements read from it.
//! - [`load`]: the [`Load`] trait and the application's [`Loads`].
//! - [`lengths`]: spring lengths without a square root or a division, for 1 kHz on a
//!   Cortex-M4F.
//! - [`stability`]: safe step bounds (Gershgorin) for each integrator and for a haptic
//!   coupling.
//! - [`force_limit`]: the range of a force limit and the clamps that keep a force within it,
//!   below the probe and the port, which both apply them.
//! - [`tool`]: the [`Tool`], the sphere at the device's tip.
//! - [`probe`]: the haptic tool: tool position in, a bounded force out, every tick, as a fixed
//!   list of stages (the contact, the coupling, the limits, the port); it touches the nodes
//!   or, through [`contact`], the surface between them.
//! - [`port`]: the probe's device port: a passivity observer and controller that keep the
//!   sampled, delayed loop through the device from giving out energy, and Colgate's condition.
//! - [`haptic_loop`]: the device's loop at its own rate between mesh steps, on the
//!   [`LocalContact`](contact::LocalContact) the last step left: the limits and the port.
//! - [`integrate`]: the [`Integrator`] contract and the seven integrators: explicit Euler,
//!   semi-implicit Euler, Stormer Verlet, position Verlet, implicit Euler, PBD and XPBD.
//! - [`model`]: [`Model`], the three parts in one value.
//! - [`fixed`]: a fixed-point kernel (i32 state and arithmetic) for cores without an FPU,
//!   converted from the same [`Mesh`].
//!
//! Units are SI throughout: m, kg, s, N, Pa.
//!
//! ## The paper
//!
//! Citations of "the paper" are by its sections: §III.1.1 (masses from tetrahedra, stiffness
//! from Young's modulus after Lloyd, Szekely and Harders 2007), §III.1.2 (Verlet from the
//! Trotter splitting), §III.1.3 (implicit Euler by Newton-Raphson), §III.1.4 (the position-based
//! mass-spring step), §IV (the square-mesh experiments and tables 2.2.1 to 2.2.3) and §V (the
//! conclusion, which gives Stormer Verlet). Its equations did not survive in its published text;
//! where a doc gives a formula, it is the one this kernel implements, with the source it
//! follows.
//!
//! ## Features
//!
//! - `libm` (default): square and cube roots from `libm`, correctly rounded.
//! - `micromath`: micromath's estimates refined by Newton steps (relative error <= 4e-7).
//! - neither: the crate's own bit-trick estimates, refined alike.
//! - `defmt`: `defmt::Format` on every public type (a summary for those holding arrays).
//!
//! The backends are additive: with several on, the first in this list wins. On hard-float ARM
//! the square root is `VSQRT.F32` whatever is chosen (see [`math`]).
//!
//! ## Placing it in firmware
//!
//! Put the mesh in flash (`static` tables from the host's `bake` command, lent by
//! [`BakedMesh::mesh`](mesh::BakedMesh::mesh)) or in a [`MeshBuffer`](mesh::MeshBuffer), and
//! the [`State`], the [`Loads`], the integrator and the [`Probe`] in `static`s: every one has a
//! `const fn new` whose value is all zero bits, so it lands in `.bss` and never passes through
//! the stack (with cortex-m-rt, declare them `static mut` inside `#[entry]`, which hands them
//! out as `&'static mut`). A position Verlet step of the baked 840-node sample takes 36 bytes of
//! RAM a node and none a spring, and no function keeps a stack frame over 1 KiB; the firmware
//! in `firmware/mps2-an386` shows the whole loop and reports both.
//!
//! On hard-float Cortex-M the spring loop, the explicit integrators' node passes and the
//! implicit step's block product are Thumb-2 assembly doing the Rust loops' operations in their
//! order (bit for bit the host's results): 49 instructions a spring and 34 to 44 a node, and a
//! CG product 51 an edge and 24 a node. For a 1 kHz loop on an M4F, wrap the
//! integrator in [`Refined`](integrate::Refined): no square root or division in the spring
//! loop, the forces equal to f32 rounding ([`lengths`]).
#![no_std]
#![deny(missing_docs)]
#![deny(missing_debug_implementations)]
#![deny(unsafe_code)]
#![forbid(unsafe_op_in_unsafe_fn)]

/// The README's example, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

/// The reproduction page's example of the kernel alone, compiled and run as a doc test.
#[cfg(doctest)]
#[doc = include_str!("../docs/reproduction.md")]
pub struct ReproductionDoctests;

mod block_loop;
mod cg_loop;
pub mod contact;
pub mod error;
pub mod fixed;
pub mod force_limit;
pub mod haptic_loop;
pub mod integrate;
pub mod lengths;
pub mod load;
pub mod material;
pub mod math;
pub mod mesh;
pub mod model;
mod node_loop;
pub mod port;
pub mod probe;
pub mod spring;
mod spring_loop;
pub mod stability;
pub mod state;
mod summary;
pub mod tetrahedron;
pub mod tool;
pub mod volume;
mod volume_loop;

pub use error::{Capacity, Error, Param};
pub use integrate::{
    ExplicitEuler, ImplicitEuler, Integrator, Jacobian, NewtonSettings, NewtonStart, Pbd,
    PbdSettings, PositionVerlet, SemiImplicitEuler, StepReport, StormerVerlet, Termination, Xpbd,
};
pub use load::{Load, Loads, PointForce};
pub use material::{Damping, Material, PRESET_DAMPING_TIME};
pub use math::Vec3;
pub use mesh::Mesh;
pub use model::Model;
pub use probe::{Mode, Probe, ProbeSettings};
pub use spring::Spring;
pub use state::State;
pub use tetrahedron::Tetrahedron;
pub use tool::Tool;
