//! The golden-hash scenarios, shared by the host test and the firmware (both depend on this
//! crate), so both run exactly the same code.
//! Core only: no `std`, no allocation.
//!
//! Each scenario builds a mesh, loads it, steps one integrator [`STEPS`] times and hashes the
//! bits of every position and velocity. IEEE 754 makes `+ - * /` and `sqrt` correctly
//! rounded, Rust does not fuse multiply-adds unasked, and the kernel's
//! spring and node loops on the chip do the host's operations in the host's order, so the
//! host and a Cortex-M4F must agree to the bit.

use springmesh::integrate::Refined;
use springmesh::material::{Damping, Material};
use springmesh::mesh::{Mesh, MeshBuffer, Split, SpringParams, SquareMesh, TetBox};
use springmesh::{
    Error, ExplicitEuler, ImplicitEuler, Integrator, Load, Loads, NewtonSettings, NewtonStart, Pbd,
    PositionVerlet, SemiImplicitEuler, State, StormerVerlet, Termination, Vec3, Xpbd,
};

/// Steps per scenario.
pub const STEPS: usize = 100;

/// The square scenario: 10 x 5 nodes, 1 cm apart, 50 g, left edge pinned.
pub const SQUARE: SquareMesh = SquareMesh::uniform(
    10,
    5,
    0.01,
    0.05,
    SpringParams {
        stiffness: 200.0,
        damping: 0.05,
    },
);
/// Step (s) of the square scenario.
pub const SQUARE_DT: f32 = 1.0e-4;
/// The tetrahedral scenario: 3 x 2 x 2 cells of 1 cm liver, 6-split, x = 0 face pinned.
pub const TET: TetBox = TetBox::new([3, 2, 2], 0.01, Split::Six);
/// Step (s) of the tetrahedral scenario.
pub const TET_DT: f32 = 5.0e-4;

/// The integrators, by name.
pub const METHODS: [&str; 9] = [
    "explicit_euler",
    "semi_implicit_euler",
    "stormer_verlet",
    "position_verlet",
    "implicit_euler",
    "pbd",
    "xpbd",
    "semi_implicit_euler_refined",
    "position_verlet_refined",
];

/// Implicit Euler's settings in the golden runs: fixed work.
pub const NEWTON: NewtonSettings = NewtonSettings {
    newton_iterations: 2,
    cg_iterations: 20,
    tolerance: 1.0e-6,
    termination: Termination::FixedWork,
    start: NewtonStart::Prediction,
};

/// Every integrator for a state of `N` nodes and meshes of up to `S` springs, each with its
/// scratch, built in place (a `static` in the firmware).
pub struct Suite<const N: usize, const S: usize, const T: usize = 0> {
    explicit: ExplicitEuler,
    semi: SemiImplicitEuler,
    verlet: PositionVerlet,
    stormer: StormerVerlet<N>,
    implicit: ImplicitEuler<N>,
    pbd: Pbd<N, T>,
    xpbd: Xpbd<N, S, T>,
    semi_refined: Refined<SemiImplicitEuler, S>,
    verlet_refined: Refined<PositionVerlet, S>,
}

impl<const N: usize, const S: usize, const T: usize> Default for Suite<N, S, T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const S: usize, const T: usize> Suite<N, S, T> {
    /// The seven integrators and two refined ones, with their default settings until [`get`](Self::get).
    pub const fn new() -> Self {
        Suite {
            explicit: ExplicitEuler,
            semi: SemiImplicitEuler,
            verlet: PositionVerlet,
            stormer: StormerVerlet::new(),
            implicit: ImplicitEuler::new(),
            pbd: Pbd::new(),
            xpbd: Xpbd::new(),
            semi_refined: Refined::new(SemiImplicitEuler),
            verlet_refined: Refined::new(PositionVerlet),
        }
    }

    /// Integrator `method` (an index into [`METHODS`]) as new: no history, the golden
    /// settings (implicit Euler: [`NEWTON`]; PBD: defaults; XPBD: 10 sweeps).
    pub fn get(&mut self, method: usize) -> &mut dyn Integrator<N> {
        match method {
            0 => &mut self.explicit,
            1 => &mut self.semi,
            2 => {
                self.stormer.forget();
                &mut self.stormer
            }
            3 => &mut self.verlet,
            4 => {
                // NEWTON is valid (the host test checks it): the result carries no news.
                let _ = self.implicit.set_settings(NEWTON);
                &mut self.implicit
            }
            5 => &mut self.pbd,
            6 => &mut self.xpbd,
            7 => {
                self.semi_refined.lengths.forget();
                &mut self.semi_refined
            }
            _ => {
                self.verlet_refined.lengths.forget();
                &mut self.verlet_refined
            }
        }
    }
}

/// A scenario's storage: its mesh buffer, state and loads, built in place.
pub struct Scenario<const N: usize, const S: usize, const T: usize> {
    /// The mesh, built at run time.
    pub buffer: MeshBuffer<N, S, T>,
    /// The state.
    pub state: State<N>,
    /// Gravity and one point force.
    pub loads: Loads<1>,
    /// The integrators.
    pub suite: Suite<N, S, T>,
}

impl<const N: usize, const S: usize, const T: usize> Default for Scenario<N, S, T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const S: usize, const T: usize> Scenario<N, S, T> {
    /// Steps the mesh built in the buffer by integrator `method` at `dt` (s), [`STEPS`] times
    /// from the state as set up, and returns the state hash.
    pub fn run(&mut self, method: usize, dt: f32) -> Result<u64, Error> {
        let mesh = self.buffer.mesh();
        run(
            &mesh,
            &self.loads,
            &mut self.state,
            self.suite.get(method),
            dt,
        )
    }

    /// Empty storage.
    pub const fn new() -> Self {
        Scenario {
            buffer: MeshBuffer::new(),
            state: State::new(),
            loads: Loads::new(),
            suite: Suite::new(),
        }
    }
}

/// The square scenario's storage.
pub type SquareScenario = Scenario<{ SQUARE.node_count() }, { SQUARE.spring_count() }, 0>;
/// The tetrahedral scenario's storage (it keeps its tetrahedra, for PBD's direction
/// constraint).
pub type TetScenario =
    Scenario<{ TET.node_count() }, { TET.spring_count() }, { TET.tetrahedron_count() }>;

/// FNV-1a over the bits of every position and velocity.
pub fn hash<const N: usize>(s: &State<N>) -> u64 {
    let words = s
        .positions()
        .iter()
        .chain(s.velocities())
        .flat_map(|v| [v.x, v.y, v.z])
        .map(f32::to_bits);
    fnv1a(words)
}

/// FNV-1a over the little-endian bytes of `words`: the golden hashes' one hash.
pub fn fnv1a(words: impl Iterator<Item = u32>) -> u64 {
    fnv1a_more(FNV_OFFSET, words)
}

/// FNV-1a's starting value, the hash of nothing.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// [`fnv1a`] carried on from `h` (a hash so far) over more `words`.
pub fn fnv1a_more(mut h: u64, words: impl Iterator<Item = u32>) -> u64 {
    for w in words {
        for byte in w.to_le_bytes() {
            h ^= byte as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    h
}

/// Builds the square scenario: left edge pinned, gravity, 0.5 N at the middle.
pub fn square_setup(sc: &mut SquareScenario) -> Result<(), Error> {
    sc.buffer.clear();
    SQUARE.build(&mut sc.buffer)?;
    SQUARE.pin_left_edge(&mut sc.buffer)?;
    sc.state.reset(&sc.buffer.mesh())?;
    sc.loads = Loads::new();
    sc.loads.set_gravity(Vec3::new(0.0, -9.81, 0.0))?;
    let middle = SQUARE.middle().ok_or(Error::IndexOutOfRange)?;
    sc.loads.set_force(middle, Vec3::new(0.0, -0.5, 0.0))
}

/// Builds the tetrahedral scenario's mesh into `b` (cleared first): liver, x = 0 face pinned.
/// The fixed-point scenarios and the micro:bit's haptic loop build it too.
pub fn build_tet<const N: usize, const S: usize, const T: usize>(
    b: &mut MeshBuffer<N, S, T>,
) -> Result<(), Error> {
    build_tet_of(&Material::LIVER, b)
}

/// The volume scenario's material: liver with its volume terms (Poisson's ratio 0.45).
pub const VOLUME: Material = Material::LIVER.with_volume_term();

/// The undamped volume scenario's material: [`VOLUME`] damped by ratio, which gives the volume
/// terms no damper, so the steps take the volume loop without the rate.
pub const VOLUME_UNDAMPED: Material = Material {
    damping: Damping::Ratio { zeta: 0.2 },
    ..VOLUME
};

/// Builds the tetrahedral scenario's box of `material` into `b` (cleared first), x = 0 face
/// pinned.
pub fn build_tet_of<const N: usize, const S: usize, const T: usize>(
    material: &Material,
    b: &mut MeshBuffer<N, S, T>,
) -> Result<(), Error> {
    b.clear();
    TET.build(material, b)?;
    for j in 0..=TET.cells[1] {
        for k in 0..=TET.cells[2] {
            b.pin(TET.node_at(0, j, k).ok_or(Error::IndexOutOfRange)?)?;
        }
    }
    Ok(())
}

/// Builds the tetrahedral scenario: liver, x = 0 face pinned, gravity, 10 mN at the far top
/// corner.
pub fn tet_setup(sc: &mut TetScenario) -> Result<(), Error> {
    tet_setup_of(&Material::LIVER, sc)
}

/// The tetrahedral scenario in `material`.
fn tet_setup_of(material: &Material, sc: &mut TetScenario) -> Result<(), Error> {
    build_tet_of(material, &mut sc.buffer)?;
    sc.state.reset(&sc.buffer.mesh())?;
    sc.loads = Loads::new();
    sc.loads.set_gravity(Vec3::new(0.0, -9.81, 0.0))?;
    let corner = TET.node_at(3, 2, 2).ok_or(Error::IndexOutOfRange)?;
    sc.loads.set_force(corner, Vec3::new(0.0, -0.01, 0.0))
}

/// Steps `state` [`STEPS`] times by `integ` at `dt` and returns the state hash.
pub fn run<const N: usize>(
    mesh: &Mesh<'_>,
    loads: &dyn Load,
    state: &mut State<N>,
    integ: &mut dyn Integrator<N>,
    dt: f32,
) -> Result<u64, Error> {
    for _ in 0..STEPS {
        integ.step(mesh, loads, state, dt)?;
    }
    Ok(hash(state))
}

/// The sample organ mesh (TetGen lobe, liver, baked by the `bake` command).
#[path = "../data/lobe_baked.rs"]
pub mod lobe;

/// The baked lobe's storage: a state and gravity (the mesh stays in its tables).
pub struct LobeScenario {
    /// The state.
    pub state: State<{ lobe::NODES }>,
    /// Gravity.
    pub loads: Loads<0>,
    /// The integrators.
    pub suite: Suite<{ lobe::NODES }, { lobe::SPRINGS }>,
}

impl Default for LobeScenario {
    fn default() -> Self {
        Self::new()
    }
}

impl LobeScenario {
    /// Empty storage.
    pub const fn new() -> Self {
        LobeScenario {
            state: State::new(),
            loads: Loads::new(),
            suite: Suite::new(),
        }
    }
}

/// Step (s) of the lobe scenario.
pub const LOBE_DT: f32 = 1.0e-4;

/// The baked lobe's hash under `method`: read from its tables, under gravity.
pub fn lobe(sc: &mut LobeScenario, method: usize) -> Result<u64, Error> {
    let mesh = lobe::MESH.mesh()?;
    sc.state.reset(&mesh)?;
    sc.loads.set_gravity(Vec3::new(0.0, 0.0, -9.81))?;
    run(
        &mesh,
        &sc.loads,
        &mut sc.state,
        sc.suite.get(method),
        LOBE_DT,
    )
}

/// The square scenario's hash under `method`.
pub fn square(sc: &mut SquareScenario, method: usize) -> Result<u64, Error> {
    square_setup(sc)?;
    sc.run(method, SQUARE_DT)
}

/// The tetrahedral scenario's hash under `method`.
pub fn tet(sc: &mut TetScenario, method: usize) -> Result<u64, Error> {
    tet_setup(sc)?;
    sc.run(method, TET_DT)
}

/// The volume scenario's hash under `method`: the tetrahedral scenario with the volume terms
/// ([`VOLUME`]), rows `hash volume NAME`.
pub fn volume(sc: &mut TetScenario, method: usize) -> Result<u64, Error> {
    tet_setup_of(&VOLUME, sc)?;
    sc.run(method, TET_DT)
}

/// The undamped volume scenario's hash under `method`: the tetrahedral scenario in
/// [`VOLUME_UNDAMPED`], rows `hash volume-undamped NAME`.
pub fn volume_undamped(sc: &mut TetScenario, method: usize) -> Result<u64, Error> {
    tet_setup_of(&VOLUME_UNDAMPED, sc)?;
    sc.run(method, TET_DT)
}

/// The contact scenario's storage: two rows of 8 nodes.
pub type ContactScenario = Scenario<16, 40, 0>;

/// Step (s) of the contact scenario.
pub const CONTACT_DT: f32 = 1.0e-4;

/// Two chains of 8 nodes 1 cm apart, 4 mm between the rows, tied by ordinary springs; between
/// them repulsive springs, half of them at a rest length 1.5 times their length (compressed:
/// they push from the start) and half at 0.5 times (slack until the rows close up). The first
/// node of the top row is pinned; gravity and 0.2 N pull the bottom row's far end up into
/// the top one. Every step runs both spring loops, the repulsive one on springs on both sides
/// of their rest length.
pub fn contact_setup(sc: &mut ContactScenario) -> Result<(), Error> {
    sc.buffer.clear();
    for row in 0..2u16 {
        for i in 0..8u16 {
            let at = Vec3::new(0.01 * i as f32, -0.004 * row as f32, 0.0);
            sc.buffer.add_node(at, 0.002)?;
        }
    }
    for row in 0..2u16 {
        for i in 1..8u16 {
            sc.buffer
                .add_spring(8 * row + i - 1, 8 * row + i, 40.0, 0.02)?;
        }
    }
    for i in 0..8u16 {
        sc.buffer.add_spring(i, 8 + i, 40.0, 0.02)?;
    }
    for i in 0..7u16 {
        let (a, b) = (i, 8 + i + 1);
        let rest = sc.buffer.mesh().rest_positions();
        let (Some(pa), Some(pb)) = (rest.get(a as usize), rest.get(b as usize)) else {
            return Err(Error::IndexOutOfRange);
        };
        let d = *pb - *pa;
        let scale = if i % 2 == 0 { 1.5 } else { 0.5 };
        sc.buffer
            .add_repulsive_spring_with_rest(a, b, scale * d.length(), 0.01)?;
    }
    sc.buffer.pin(0)?;
    sc.state.reset(&sc.buffer.mesh())?;
    sc.loads = Loads::new();
    sc.loads.set_gravity(Vec3::new(0.0, -9.81, 0.0))?;
    sc.loads.set_force(15, Vec3::new(0.0, 0.2, 0.0))
}

/// The contact scenario's hash under `method`.
pub fn contact(sc: &mut ContactScenario, method: usize) -> Result<u64, Error> {
    contact_setup(sc)?;
    sc.run(method, CONTACT_DT)
}
