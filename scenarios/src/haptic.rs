//! The haptic golden scenario, shared by the host test and the STM32F405 firmware (which
//! steps it from its 1 kHz timer interrupt): the coarse baked lobe, read from its tables in flash, pressed 8 mm deep
//! at its top by a probe on a scripted path, one probe tick and one mesh step a millisecond,
//! for [`TICKS`] ticks. Core only: no `std`, no allocation.
//!
//! The coarse lobe (139 nodes, 746 springs; `host-tests/data/make_lobe.py` says how it was
//! meshed) is sized for that loop. Its stability bound (`stability::bounds`) allows position
//! Verlet steps up to 1.5 ms, where the 840-node sample lobe's allows 0.28 ms; and a step of it
//! is a fraction of the 168,000 cycles a millisecond at 168 MHz, where the sample's takes
//! three milliseconds (the cycle table in docs/firmware.md).

use springmesh::contact::{Boundary, ProxySettings};
use springmesh::integrate::Refined;
use springmesh::mesh::Mesh;
use springmesh::port::PortSettings;
use springmesh::{
    stability, Error, Integrator, Loads, PositionVerlet, Probe, ProbeSettings, State, Tool, Vec3,
};

/// The coarse lobe (TetGen, liver, baked by the `bake` command; nodes with x < -2 cm pinned).
#[path = "../data/lobe_coarse_baked.rs"]
pub mod lobe_coarse;

/// Ticks a run.
pub const TICKS: u32 = 1000;
/// The tick and the mesh step (s): 1 kHz.
pub const DT: f32 = 1.0e-3;
/// The integrators of the haptic loop, by name (rows `hash haptic NAME` of the golden file).
pub const METHODS: [&str; 2] = ["position_verlet", "position_verlet_refined"];

/// How the probe touches the lobe.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Touch {
    /// The nodes inside the tool's sphere (`Probe::tick`): rows `hash haptic NAME`.
    Nodes,
    /// The surface, by the proxy on the baked boundary (`Probe::surface_tick`): rows
    /// `hash proxy NAME`.
    Surface,
}

/// The two contacts, by the scenario name of their golden rows.
pub const TOUCHES: [(&str, Touch); 2] = [("haptic", Touch::Nodes), ("proxy", Touch::Surface)];
/// Nodes the probe can couple at once.
pub const COUPLED: usize = 24;
/// The tool's radius (m).
pub const TOOL_RADIUS: f32 = 0.004;
/// Deepest press below the lobe's top (m).
pub const DEPTH: f32 = 0.008;
/// Ticks of one press, in and out: 32 ms, so 0.5 m/s.
pub const PRESS_TICKS: u32 = 32;
/// The lobe's top, where its surface meets the z axis (m).
const TOP: f32 = 0.016;

/// A haptic loop's storage, built in place (a `static` in the firmware): the state, gravity,
/// the probe and the two integrators (the mesh stays in its tables).
pub struct Haptic {
    /// The state.
    pub state: State<{ lobe_coarse::NODES }>,
    /// Gravity.
    pub loads: Loads<0>,
    /// The probe.
    pub probe: Probe<COUPLED>,
    verlet: PositionVerlet,
    refined: Refined<PositionVerlet, { lobe_coarse::SPRINGS }>,
    method: usize,
    /// The lobe's baked boundary, lent when the probe touches the surface.
    boundary: Option<Boundary<'static>>,
}

impl Default for Haptic {
    fn default() -> Self {
        Self::new()
    }
}

impl Haptic {
    /// Empty storage.
    pub const fn new() -> Self {
        Haptic {
            state: State::new(),
            loads: Loads::new(),
            probe: Probe::new(),
            verlet: PositionVerlet,
            refined: Refined::new(PositionVerlet),
            method: 0,
            boundary: None,
        }
    }

    /// Sets the lobe at rest under gravity, couples the probe at half the stiffest stable
    /// coupling, and readies integrator `method` (an index into [`METHODS`]): the refined
    /// lengths are set exactly here, so that every tick does the same work.
    pub fn set_up(&mut self, mesh: &Mesh<'_>, method: usize) -> Result<(), Error> {
        self.set_up_touching(mesh, method, Touch::Nodes)
    }

    /// [`set_up`](Self::set_up), the probe touching as `touch` says (the surface's boundary
    /// from the baked tables, checked against `mesh`).
    pub fn set_up_touching(
        &mut self,
        mesh: &Mesh<'_>,
        method: usize,
        touch: Touch,
    ) -> Result<(), Error> {
        self.boundary = match touch {
            Touch::Nodes => None,
            Touch::Surface => Some(Boundary::new(
                &lobe_coarse::BOUNDARY,
                &lobe_coarse::BOUNDARY_NEIGHBOURS,
                mesh,
            )?),
        };
        self.method = method;
        self.state.reset(mesh)?;
        self.loads.set_gravity(Vec3::new(0.0, 0.0, -9.81))?;
        let k = stability::max_coupling_stiffness(mesh, &mut self.state, DT, 0.01);
        let settings = ProbeSettings {
            stiffness: 0.5 * k,
            damping: 0.01,
            max_force: 5.0,
            max_slew: 0.5,
            dt: DT,
            device_dt: DT,
        };
        // Set in place, not `Probe::new()` copied in: that is a whole probe on the stack
        // (976 B at G = 24), most of a set-up frame over 1 KiB.
        self.probe.set_proxy(ProxySettings::DEFAULT)?;
        self.probe.set_port(PortSettings::DEFAULT)?;
        self.probe.configure(settings, mesh, &mut self.state)?;
        self.refined.lengths.prepare(mesh, &self.state)
    }

    /// The tool at tick `k`: above the top, down [`DEPTH`] into it and back up at 0.5 m/s.
    pub fn tool(k: u32) -> Tool {
        let phase = (k % PRESS_TICKS) as f32 / PRESS_TICKS as f32;
        let depth = 2.0 * DEPTH * if phase < 0.5 { phase } else { 1.0 - phase };
        Tool {
            position: Vec3::new(0.0, 0.0, TOP + TOOL_RADIUS - depth),
            radius: TOOL_RADIUS,
        }
    }

    /// The probe's tick `k`: couples the tool to the mesh and returns the device force (N).
    pub fn touch(&mut self, mesh: &Mesh<'_>, k: u32) -> Result<Vec3, Error> {
        match &self.boundary {
            Some(b) => self.probe.surface_tick(mesh, b, &self.state, Self::tool(k)),
            None => self.probe.tick(mesh, &self.state, Self::tool(k)),
        }
    }

    /// One mesh step of [`DT`] under gravity and the probe's forces.
    pub fn step(&mut self, mesh: &Mesh<'_>) -> Result<(), Error> {
        let loads = (&self.loads, &self.probe);
        let integrator: &mut dyn Integrator<{ lobe_coarse::NODES }> = match self.method {
            0 => &mut self.verlet,
            _ => &mut self.refined,
        };
        integrator
            .step(mesh, &loads, &mut self.state, DT)
            .map(|_| ())
    }
}

/// The haptic scenario's hash under `method`: [`TICKS`] ticks of touch and step from rest.
pub fn run(h: &mut Haptic, method: usize) -> Result<u64, Error> {
    run_touching(h, method, Touch::Nodes)
}

/// The device forces (N) of the proxy scenario under `method` ([`TICKS`] ticks of
/// [`run_touching`] with [`Touch::Surface`]), each handed to `each` as it comes, and their
/// hash (FNV-1a over the bits of x, y and z, tick by tick): the row `hash proxy_forces NAME`,
/// which the browser page's scripted press reproduces in WebAssembly (`web/`).
pub fn proxy_forces(
    h: &mut Haptic,
    method: usize,
    mut each: impl FnMut(Vec3),
) -> Result<u64, Error> {
    let mut hash = crate::golden::FNV_OFFSET;
    press(h, method, Touch::Surface, |f| {
        each(f);
        hash = crate::golden::fnv1a_more(hash, [f.x, f.y, f.z].map(f32::to_bits).into_iter());
    })?;
    Ok(hash)
}

/// [`run`], the probe touching as `touch` says.
pub fn run_touching(h: &mut Haptic, method: usize, touch: Touch) -> Result<u64, Error> {
    press(h, method, touch, |_| ())?;
    Ok(crate::golden::hash(&h.state))
}

/// The scenario from rest: set up, then [`TICKS`] ticks of touch and step, each tick's device
/// force (N) handed to `each`.
fn press(
    h: &mut Haptic,
    method: usize,
    touch: Touch,
    mut each: impl FnMut(Vec3),
) -> Result<(), Error> {
    let mesh = lobe_coarse::MESH.mesh()?;
    h.set_up_touching(&mesh, method, touch)?;
    for k in 0..TICKS {
        each(h.touch(&mesh, k)?);
        h.step(&mesh)?;
    }
    Ok(())
}
