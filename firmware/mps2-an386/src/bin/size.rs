//! A minimal firmware for the size report: a mesh, its state and loads in `static`s and the
//! integrators chosen by features, stepped a few times so that nothing is optimised away.
//!
//! `report.sh` builds it with `--features mesh-50|mesh-200|mesh-800|lobe` and optionally one
//! `only-*` feature (one integrator, or `only-none` for the baseline without a step), and reads
//! flash and RAM from the ELF: the flash of a step with everything it calls is an `only-*`
//! build's less the baseline's. With `lobe` the mesh is the baked organ sample, read from its
//! flash tables: RAM holds only the state and the loads.
#![no_std]
#![no_main]

use panic_halt as _;

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use springmesh::integrate::Refined;
use springmesh::{
    ExplicitEuler, Integrator, Loads, PositionVerlet, SemiImplicitEuler, State, Vec3,
};

// The size build steps the mesh alone: the boundary tables it does not link are the baker's
// too.
#[cfg(feature = "lobe")]
use springmesh_scenarios::golden::lobe;
#[cfg(not(feature = "lobe"))]
use springmesh_scenarios::timing_mesh;

#[cfg(feature = "lobe")]
const N: usize = lobe::NODES;
#[cfg(feature = "lobe")]
const S: usize = lobe::SPRINGS;

#[cfg(all(not(feature = "lobe"), feature = "mesh-50"))]
const MESH: springmesh::mesh::SquareMesh = timing_mesh::mesh(10, 5);
#[cfg(all(not(feature = "lobe"), feature = "mesh-800"))]
const MESH: springmesh::mesh::SquareMesh = timing_mesh::mesh(40, 20);
#[cfg(not(any(feature = "lobe", feature = "mesh-50", feature = "mesh-800")))]
const MESH: springmesh::mesh::SquareMesh = timing_mesh::mesh(20, 10);
#[cfg(not(feature = "lobe"))]
const N: usize = MESH.node_count();
#[cfg(not(feature = "lobe"))]
const S: usize = MESH.spring_count();

/// Point forces the size build leaves room for.
const LOADS: usize = 4;

/// The integrators that keep scratch, in one static.
struct Integrators {
    stormer: springmesh::StormerVerlet<N>,
    implicit: springmesh::ImplicitEuler<N>,
    pbd: springmesh::Pbd<N>,
    xpbd: springmesh::Xpbd<N, S>,
    verlet_refined: Refined<PositionVerlet, S>,
    semi_refined: Refined<SemiImplicitEuler, S>,
}

impl Integrators {
    const fn new() -> Self {
        Integrators {
            stormer: springmesh::StormerVerlet::new(),
            implicit: springmesh::ImplicitEuler::new(),
            pbd: springmesh::Pbd::new(),
            xpbd: springmesh::Xpbd::new(),
            verlet_refined: Refined::new(PositionVerlet),
            semi_refined: Refined::new(SemiImplicitEuler),
        }
    }
}

/// Whether every integrator is exercised: no `only-*` feature.
const ALL: bool = !cfg!(any(
    feature = "only-verlet",
    feature = "only-semi",
    feature = "only-explicit",
    feature = "only-stormer",
    feature = "only-verlet-refined",
    feature = "only-semi-refined",
    feature = "only-none"
));

#[entry]
fn main() -> ! {
    static mut STATE: State<N> = State::new();
    static mut LOADS_SET: Loads<LOADS> = Loads::new();
    #[cfg(not(feature = "lobe"))]
    static mut BUFFER: springmesh::mesh::MeshBuffer<N, S> = springmesh::mesh::MeshBuffer::new();
    static mut INTEGRATORS: Integrators = Integrators::new();

    #[cfg(feature = "lobe")]
    let Ok(mesh) = lobe::MESH.mesh() else {
        halt()
    };
    #[cfg(not(feature = "lobe"))]
    let mesh = {
        let _ = MESH.build(BUFFER);
        let _ = MESH.pin_left_edge(BUFFER);
        BUFFER.mesh()
    };
    let _ = STATE.reset(&mesh);
    let _ = LOADS_SET.set_force(3, Vec3::new(0.0, -0.1, 0.0));
    let loads: &Loads<LOADS> = LOADS_SET;
    let state: &mut State<N> = STATE;
    let mut exercise = |on: bool, integ: &mut dyn Integrator<N>| {
        if on {
            for _ in 0..3 {
                let _ = integ.step(&mesh, loads, state, 1.0e-4);
            }
        }
    };
    exercise(ALL || cfg!(feature = "only-verlet"), &mut PositionVerlet);
    exercise(ALL || cfg!(feature = "only-explicit"), &mut ExplicitEuler);
    exercise(ALL || cfg!(feature = "only-semi"), &mut SemiImplicitEuler);
    let i = INTEGRATORS;
    exercise(ALL || cfg!(feature = "only-stormer"), &mut i.stormer);
    exercise(
        ALL || cfg!(feature = "only-verlet-refined"),
        &mut i.verlet_refined,
    );
    exercise(
        ALL || cfg!(feature = "only-semi-refined"),
        &mut i.semi_refined,
    );
    exercise(ALL, &mut i.implicit);
    exercise(ALL, &mut i.pbd);
    exercise(ALL, &mut i.xpbd);
    core::hint::black_box(STATE.positions().first());
    debug::exit(debug::EXIT_SUCCESS);
    halt()
}

/// Where the firmware ends: semihosting's exit returns only when no debugger is attached.
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}
