//! Real tissue at a haptic coupling: the coarse lobe baked at 30 kPa with the volume terms
//! (Poisson's ratio 0.45), stepped implicitly at 10 ms with a 2 kN/m coupling inside the
//! solve and its matrix assembled once a Newton iteration
//! ([`ImplicitEuler::step_assembled`]), pressed 4 mm at its top through the proxy. No
//! explicit step takes this mesh at 10 ms (its safe step is 50 us) nor this coupling at any
//! step near it. Host and firmware print its hash (`hash stiff implicit_euler`); the firmware
//! counts its step.

use springmesh::contact::{Boundary, ImplicitCoupling, LocalContact, ProxySettings};
use springmesh::haptic_loop::{HapticLoop, HapticSettings};
use springmesh::mesh::Mesh;
use springmesh::port::PortSettings;
use springmesh::{
    Error, ImplicitEuler, Jacobian, Loads, NewtonSettings, Probe, ProbeSettings, State, Tool, Vec3,
};

/// The coarse lobe at 30 kPa with the volume terms, baked by the `bake` command.
#[path = "../data/lobe_stiff_baked.rs"]
pub mod lobe_stiff;

/// The mesh step (s).
pub const DT: f32 = 0.01;
/// Device ticks a mesh step in [`run_two_rate`]: 1 kHz.
pub const DEVICE_TICKS: u32 = 10;
/// The device's loop in [`run_two_rate`]: 1 kHz, a 5 N limit, a 0.5 N slew a tick.
pub const DEVICE: HapticSettings = HapticSettings {
    dt: DT / DEVICE_TICKS as f32,
    max_force: 5.0,
    max_slew: 0.5,
};
/// Device ticks a mesh step in [`run_pipelined`]: the mesh at 20 Hz, each step begun on the
/// tick it is handed the tool and its model rendered from the tick it was due, one mesh
/// period later. Under QEMU (62,500 instructions a millisecond) the step and its model take
/// some 3 million instructions, 48 ms, with the device's ticks preempting them.
pub const PIPELINE_TICKS: u32 = 50;
/// The mesh step of [`run_pipelined`] (s): [`PIPELINE_TICKS`] device ticks.
pub const PIPELINE_DT: f32 = 0.05;
/// The margin (m) within which [`run_pipelined`]'s mesh takes the contact
/// ([`Stiff::touch_with`]): four mesh periods of the press's 10 mm/s, so that the first model
/// holding the surface is the device's before the tool reaches it.
pub const PIPELINE_MARGIN: f32 = 0.002;
/// Device ticks of [`run_pipelined`]: 10 s at 1 kHz, the press of [`Stiff::tool_at`] and then
/// the tool held.
pub const PIPELINE_RUN: u32 = 10_000;
/// Steps of the scenario: 0.5 s down 4 mm, 0.5 s held.
pub const STEPS: u32 = 100;
/// The coupling's stiffness (N/m): a desktop haptic device's wall.
pub const COUPLING: f32 = 2000.0;
/// Two Newton iterations of 8 CG iterations, fixed work: the second Newton iteration puts the
/// pushing-only contact right where the first one's prediction had it let go.
pub const SETTINGS: NewtonSettings = NewtonSettings::new(2, 8);
/// Room for the proxy's widest patch on this surface (the baker's 18).
pub const G: usize = 24;
/// The tool's radius (m).
pub const TOOL_RADIUS: f32 = 0.004;
/// How far the tool presses in (m).
pub const DEPTH: f32 = 0.004;
/// The lobe's top at rest (m).
const TOP: f32 = 0.016;

/// The scenario's storage, built in place (a `static` in the firmware).
pub struct Stiff {
    /// The state.
    pub state: State<{ lobe_stiff::NODES }>,
    /// Gravity.
    pub loads: Loads<0>,
    /// The proxy: its contact and patch (its own explicit coupling is not applied).
    pub probe: Probe<G>,
    /// The contact of this step, in the solve.
    pub coupling: ImplicitCoupling<G>,
    implicit: ImplicitEuler<{ lobe_stiff::NODES }>,
    jacobian: Jacobian<{ lobe_stiff::NODES }, { lobe_stiff::SPRINGS }, { lobe_stiff::TETRAHEDRA }>,
    boundary: Option<Boundary<'static>>,
    last: Option<Vec3>,
    /// The mesh step (s) set-up gave: [`DT`], or [`PIPELINE_DT`] in [`run_pipelined`]; 0
    /// before (so that the firmware's static of it is zero bits, `.bss`).
    dt: f32,
}

impl Default for Stiff {
    fn default() -> Self {
        Self::new()
    }
}

impl Stiff {
    /// Empty storage.
    pub const fn new() -> Self {
        Stiff {
            state: State::new(),
            loads: Loads::new(),
            probe: Probe::new(),
            coupling: ImplicitCoupling::new(),
            implicit: ImplicitEuler::new(),
            jacobian: Jacobian::new(),
            boundary: None,
            last: None,
            dt: 0.0,
        }
    }

    /// The lobe at rest under gravity, the proxy on its baked boundary, its step [`DT`].
    pub fn set_up(&mut self, mesh: &Mesh<'_>) -> Result<(), Error> {
        self.set_up_at(mesh, DT)
    }

    /// [`set_up`](Self::set_up) with a mesh step of `dt` (s).
    pub fn set_up_at(&mut self, mesh: &Mesh<'_>, dt: f32) -> Result<(), Error> {
        springmesh::integrate::check_step(dt)?;
        self.dt = dt;
        self.boundary = Some(Boundary::new(
            &lobe_stiff::BOUNDARY,
            &lobe_stiff::BOUNDARY_NEIGHBOURS,
            mesh,
        )?);
        self.state.reset(mesh)?;
        self.loads.set_gravity(Vec3::new(0.0, 0.0, -9.81))?;
        self.implicit.set_settings(SETTINGS)?;
        self.jacobian.set_up(mesh)?;
        self.coupling.clear();
        self.last = None;
        // The probe is configured for its contact alone: its own coupling, checked against
        // an explicit step, is never applied, so a short step and a soft spring pass.
        let own = ProbeSettings {
            stiffness: 1.0,
            damping: 0.0,
            max_force: 10.0,
            max_slew: 10.0,
            dt: 1.0e-6,
            device_dt: DT,
        };
        self.probe.set_proxy(ProxySettings::DEFAULT)?;
        self.probe.configure(own, mesh, &mut self.state)?;
        Ok(())
    }

    /// The tool at step `k`: from 1 mm above the top down 4 mm into it over 50 steps, then
    /// held.
    pub fn tool(k: u32) -> Tool {
        Self::tool_at(k as f32)
    }

    /// The tool `t` steps in (a fraction between steps: the device's ticks).
    pub fn tool_at(t: f32) -> Tool {
        let down = (t / 50.0).min(1.0);
        Tool {
            position: Vec3::new(
                0.0,
                0.0,
                TOP + 1.0e-3 + TOOL_RADIUS - (DEPTH + 1.0e-3) * down,
            ),
            radius: TOOL_RADIUS,
        }
    }

    /// The proxy's contact for the tool at step `k`, into the coupling.
    pub fn touch(&mut self, mesh: &Mesh<'_>, k: u32) -> Result<(), Error> {
        self.touch_with(mesh, Self::tool(k), 0.0)
    }

    /// The proxy's contact for `tool`, into the coupling; its velocity from the last touch's,
    /// one mesh step before. The proxy takes the contact for the tool's sphere grown by
    /// `margin` (m): within it of the surface, the coupling is set but clear (pushing only, it
    /// adds nothing to the step), and the local model it leaves holds the surface's plane, so
    /// that a device between steps feels the surface the tick it reaches it.
    pub fn touch_with(&mut self, mesh: &Mesh<'_>, tool: Tool, margin: f32) -> Result<(), Error> {
        let Some(b) = &self.boundary else {
            return Err(Error::Unconfigured);
        };
        let reach = Tool::new(tool.position, tool.radius + margin);
        self.probe.surface_tick(mesh, b, &self.state, reach)?;
        let v = self
            .last
            .map_or(Vec3::ZERO, |p| (tool.position - p) * (1.0 / self.dt));
        self.last = Some(tool.position);
        self.probe
            .implicit_coupling(&self.state, tool, v, (COUPLING, 0.0), &mut self.coupling)
    }

    /// One mesh step with the coupling in the solve: the device force (N), the
    /// opposite of the coupling's force on the mesh at the step's end.
    pub fn step(&mut self, mesh: &Mesh<'_>) -> Result<Vec3, Error> {
        let system = (&self.coupling, &mut self.jacobian);
        self.implicit
            .step_assembled(mesh, &self.loads, &mut self.state, self.dt, system)?;
        Ok(-self
            .coupling
            .force(self.state.positions(), self.state.velocities()))
    }

    /// The mesh task's work for the step begun at device tick `k` of [`run_pipelined`]: the
    /// contact for the tool there, the step and its local model.
    pub fn mesh_task(&mut self, mesh: &Mesh<'_>, k: u32) -> Result<LocalContact, Error> {
        self.touch_with(mesh, pipeline_tool(k), PIPELINE_MARGIN)?;
        self.step(mesh)?;
        self.local_model(mesh)
    }

    /// What the last step leaves the device's loop at the two rates: its local contact
    /// model (the compliance by one CG solve of the step's assembled matrix).
    pub fn local_model(&mut self, mesh: &Mesh<'_>) -> Result<LocalContact, Error> {
        let system = (&self.coupling, &mut self.jacobian);
        LocalContact::after_assembled_step(&mut self.implicit, mesh, &self.state, self.dt, system)
    }
}

/// The scenario from rest: [`STEPS`] steps of touch and step; the hash of every device force
/// and then the final state (FNV-1a over their bits), and the last device force (N).
pub fn run(s: &mut Stiff) -> Result<(u64, Vec3), Error> {
    let mesh = lobe_stiff::MESH.mesh()?;
    s.set_up(&mesh)?;
    let mut hash = crate::golden::FNV_OFFSET;
    let mut f = Vec3::ZERO;
    for k in 0..STEPS {
        s.touch(&mesh, k)?;
        f = s.step(&mesh)?;
        hash = crate::golden::fnv1a_more(hash, [f.x, f.y, f.z].map(f32::to_bits).into_iter());
    }
    Ok((with_state(hash, &s.state), f))
}

/// The scenario at two rates: each mesh step as [`run`]'s, then its local contact model
/// handed to a [`HapticLoop`] that ticks [`DEVICE_TICKS`] times before the next step, the
/// tool moving on between them. The hash of every device tick's force and then the final
/// state, and the last device force (N).
pub fn run_two_rate(s: &mut Stiff) -> Result<(u64, Vec3), Error> {
    let mesh = lobe_stiff::MESH.mesh()?;
    s.set_up(&mesh)?;
    let mut device = HapticLoop::new(DEVICE, PortSettings::DEFAULT)?;
    let mut hash = crate::golden::FNV_OFFSET;
    let mut f = Vec3::ZERO;
    for k in 0..STEPS {
        s.touch(&mesh, k)?;
        s.step(&mesh)?;
        device.set_model(s.local_model(&mesh)?);
        for j in 1..=DEVICE_TICKS {
            let t = k as f32 + j as f32 / DEVICE_TICKS as f32;
            f = device.tick(Stiff::tool_at(t))?;
            hash = crate::golden::fnv1a_more(hash, [f.x, f.y, f.z].map(f32::to_bits).into_iter());
        }
    }
    Ok((with_state(hash, &s.state), f))
}

/// The tool at device tick `k` of [`run_pipelined`]: [`Stiff::tool_at`] in device time.
pub fn pipeline_tool(k: u32) -> Tool {
    Stiff::tool_at(k as f32 / DEVICE_TICKS as f32)
}

/// The two rates as two tasks run them, in order: every [`PIPELINE_TICKS`] device ticks the
/// device's loop takes the model of the mesh step begun one mesh period before and hands
/// the mesh the tool, whose step of [`PIPELINE_DT`] runs while the device ticks on. The
/// STM32F405's two-task firmware runs this schedule with the mesh in a task of its own and
/// prints the same hash: of every device tick's force, then the final state. Also the last
/// device force (N).
pub fn run_pipelined(s: &mut Stiff) -> Result<(u64, Vec3), Error> {
    run_pipelined_with(s, |_| ())
}

/// [`run_pipelined`], handing `each` every device tick's force (N).
pub fn run_pipelined_with(s: &mut Stiff, mut each: impl FnMut(Vec3)) -> Result<(u64, Vec3), Error> {
    let mesh = lobe_stiff::MESH.mesh()?;
    s.set_up_at(&mesh, PIPELINE_DT)?;
    let mut device = HapticLoop::new(DEVICE, PortSettings::DEFAULT)?;
    let mut pending = None;
    let mut hash = crate::golden::FNV_OFFSET;
    let mut f = Vec3::ZERO;
    for k in 0..PIPELINE_RUN {
        if k % PIPELINE_TICKS == 0 {
            if let Some(model) = pending.take() {
                device.set_model(model);
            }
            pending = Some(s.mesh_task(&mesh, k)?);
        }
        f = device.tick(pipeline_tool(k))?;
        each(f);
        hash = crate::golden::fnv1a_more(hash, [f.x, f.y, f.z].map(f32::to_bits).into_iter());
    }
    Ok((with_state(hash, &s.state), f))
}

/// `hash` carried on over `s`'s state: the end of [`run_pipelined`]'s hash, for a firmware
/// that hashes the device forces in one task and steps the mesh in another.
pub fn hash_state(hash: u64, s: &Stiff) -> u64 {
    with_state(hash, &s.state)
}

/// `hash` carried on over every position and then every velocity of `state`.
fn with_state(hash: u64, state: &State<{ lobe_stiff::NODES }>) -> u64 {
    let words = state
        .positions()
        .iter()
        .chain(state.velocities())
        .flat_map(|v| [v.x, v.y, v.z])
        .map(f32::to_bits);
    crate::golden::fnv1a_more(hash, words)
}
