//! springmesh in the browser: the coarse lobe (the haptic loop's 139 nodes, baked) pressed by
//! a tool the page moves, stepped by the kernel's own `#![no_std]` code compiled to
//! `wasm32-unknown-unknown`. Plain `extern "C"` exports, no allocation: the page's JavaScript
//! (`www/main.js`) reads the positions, the force and the contact straight from this
//! module's memory.
//!
//! Two simulations live here. The page's own, which its controls set (`sm_configure`) and its
//! frame loop ticks (`sm_tick`). And the scripted press (`sm_press`), the haptic scenario of
//! the firmware and the host (`springmesh_scenarios::haptic::proxy_forces`), whose device
//! forces must hash to the golden row `hash proxy_forces position_verlet`.
#![no_std]

use core::fmt::Write;
use springmesh::contact::{Boundary, ProxySettings};
use springmesh::mesh::{MeshBuffer, TetMesh, TetSource};
use springmesh::{
    stability, Error, ImplicitEuler, Integrator, Loads, Material, PositionVerlet, Probe,
    ProbeSettings, SemiImplicitEuler, State, Tool, Vec3,
};
use springmesh_scenarios::haptic::{self, lobe_coarse as lobe, Haptic};

const N: usize = lobe::NODES;
const S: usize = lobe::SPRINGS;
const T: usize = lobe::TETRAHEDRA;
/// Nodes the probe can couple: the lobe's widest patch is 18.
const G: usize = 24;
/// Forces of the scripted press: x, y, z a tick.
const PRESS: usize = 3 * haptic::TICKS as usize;

/// What the page set, kept so that a refused setting falls back to the last good one.
#[derive(Clone, Copy, PartialEq)]
struct Settings {
    /// Young's modulus (Pa).
    youngs_modulus: f32,
    /// Poisson's ratio (1) of the volume terms; 0 for springs alone.
    poissons_ratio: f32,
    /// The coupling (N/m); 0 for half the stiffest the step holds.
    coupling: f32,
    /// Coefficient of friction (1), static; the dynamic one is 0.8 of it.
    friction: f32,
    /// 0 position Verlet, 1 semi-implicit Euler, 2 implicit Euler.
    integrator: u32,
    /// The mesh step and the haptic tick (s).
    dt: f32,
}

const START: Settings = Settings {
    youngs_modulus: 3500.0,
    poissons_ratio: 0.0,
    coupling: 0.0,
    friction: 0.0,
    integrator: 0,
    dt: 1.0e-3,
};

struct Page {
    nodes: [[f32; 3]; N],
    tetrahedra: [[u16; 4]; T],
    buffer: MeshBuffer<N, S, T>,
    state: State<N>,
    gravity: Loads<0>,
    probe: Probe<G>,
    implicit: ImplicitEuler<N>,
    settings: Settings,
    good: Option<Settings>,
    /// The lobe's surface, checked against the mesh once a set-up.
    boundary: Option<Boundary<'static>>,
    /// The coupling in use (N/m) and the ceiling at the step (N/m).
    coupling: [f32; 2],
    /// The last tick's device force (N).
    force: [f32; 3],
    /// The proxy's contact point (m) and 1 in contact, 0 out.
    contact: [f32; 4],
    /// The nodes the last tick coupled.
    coupled: heapless::Vec<u32, G>,
    /// The last refusal or error, in the kernel's words.
    text: heapless::String<256>,
    press: Haptic,
    forces: [f32; PRESS],
}

static mut PAGE: Page = Page {
    nodes: [[0.0; 3]; N],
    tetrahedra: [[0; 4]; T],
    buffer: MeshBuffer::new(),
    state: State::new(),
    gravity: Loads::new(),
    probe: Probe::new(),
    implicit: ImplicitEuler::new(),
    settings: START,
    good: None,
    boundary: None,
    coupling: [0.0; 2],
    force: [0.0; 3],
    contact: [0.0; 4],
    coupled: heapless::Vec::new(),
    text: heapless::String::new(),
    press: Haptic::new(),
    forces: [0.0; PRESS],
};

/// The module's one simulation. wasm32 here is single-threaded and no export calls another,
/// so one `&mut` at a time.
fn page() -> &'static mut Page {
    // SAFETY: see above: no two references to PAGE are ever alive together.
    #[allow(static_mut_refs)]
    unsafe {
        &mut *core::ptr::addr_of_mut!(PAGE)
    }
}

impl Page {
    fn say(&mut self, what: core::fmt::Arguments<'_>) {
        self.text.clear();
        let _ = self.text.write_fmt(what);
    }

    /// Builds the lobe of `s`'s material from the baked tables (the baked mesh's own pins),
    /// sets it at rest under gravity and couples the probe.
    fn set_up(&mut self, s: Settings) -> Result<(), Error> {
        let mut material = Material {
            youngs_modulus: s.youngs_modulus,
            ..Material::LIVER
        };
        if s.poissons_ratio > 0.0 {
            material = material
                .with_poissons_ratio(s.poissons_ratio)
                .with_volume_term();
        }
        material.validate()?;
        self.buffer.clear();
        TetMesh {
            nodes: &self.nodes,
            tetrahedra: &self.tetrahedra,
        }
        .build(&material, &mut self.buffer)?;
        for (i, &w) in lobe::INVERSE_MASSES.iter().enumerate() {
            if w == 0.0 {
                self.buffer.pin(i as u16)?;
            }
        }
        let mesh = self.buffer.mesh();
        self.boundary = Some(Boundary::new(
            &lobe::BOUNDARY,
            &lobe::BOUNDARY_NEIGHBOURS,
            &mesh,
        )?);
        self.state.reset(&mesh)?;
        self.gravity.set_gravity(Vec3::new(0.0, 0.0, -9.81))?;
        let damping = 0.01 * s.dt / 1.0e-3;
        let ceiling = stability::max_coupling_stiffness(&mesh, &mut self.state, s.dt, damping);
        // Half the ceiling by default; where the step takes no coupling at all, a nominal
        // 1 N/m, which the probe then refuses naming the longest step that takes it.
        let stiffness = match s.coupling {
            c if c > 0.0 => c,
            _ if ceiling > 0.0 => 0.5 * ceiling,
            _ => 1.0,
        };
        self.coupling = [stiffness, ceiling];
        self.probe.set_proxy(ProxySettings {
            static_friction: s.friction,
            dynamic_friction: 0.8 * s.friction,
            ..ProxySettings::DEFAULT
        })?;
        let settings = ProbeSettings {
            stiffness,
            damping,
            max_force: 5.0,
            max_slew: 0.5 * s.dt / 1.0e-3,
            dt: s.dt,
            device_dt: s.dt,
        };
        self.probe.configure(settings, &mesh, &mut self.state)?;
        self.settings = s;
        Ok(())
    }
}

/// Sets the page's simulation: Young's modulus (Pa), Poisson's ratio (0 for springs alone),
/// the coupling (N/m, 0 for half the ceiling), friction, the integrator (0 position Verlet,
/// 1 semi-implicit Euler, 2 implicit Euler) and the step (s). 0 when taken; 1 when refused:
/// the kernel's refusal is then the text (`sm_text`), and the last good settings run on.
#[no_mangle]
pub extern "C" fn sm_configure(
    youngs_modulus: f32,
    poissons_ratio: f32,
    coupling: f32,
    friction: f32,
    integrator: u32,
    dt: f32,
) -> i32 {
    let p = page();
    if p.good.is_none() {
        for (n, v) in p.nodes.iter_mut().zip(lobe::POSITIONS.iter()) {
            *n = [v.x, v.y, v.z];
        }
        for (t, tet) in p.tetrahedra.iter_mut().zip(lobe::TETRAHEDRON_TABLE.iter()) {
            *t = tet.nodes();
        }
    }
    let s = Settings {
        youngs_modulus,
        poissons_ratio,
        coupling,
        friction,
        integrator: integrator.min(2),
        dt,
    };
    match p.set_up(s) {
        Ok(()) => {
            p.good = Some(s);
            p.text.clear();
            0
        }
        Err(e) => {
            if let Some(good) = p.good {
                let _ = p.set_up(good);
            }
            p.say(format_args!("{e}"));
            1
        }
    }
}

/// One haptic tick and one mesh step with the tool's centre at `(x, y, z)` (m) and its
/// radius `r` (m). 0 when it ran; 1 when the kernel refused the tool or the step diverged:
/// the text says which, and the lobe is set up again from the last good settings.
#[no_mangle]
pub extern "C" fn sm_tick(x: f32, y: f32, z: f32, r: f32) -> i32 {
    let p = page();
    let ran = (|| {
        let mesh = p.buffer.mesh();
        let boundary = p.boundary.as_ref().ok_or(Error::Unconfigured)?;
        let tool = Tool::new(Vec3::new(x, y, z), r);
        let f = p.probe.surface_tick(&mesh, boundary, &p.state, tool)?;
        let loads = (&p.gravity, &p.probe);
        let dt = p.settings.dt;
        match p.settings.integrator {
            0 => PositionVerlet.step(&mesh, &loads, &mut p.state, dt),
            1 => SemiImplicitEuler.step(&mesh, &loads, &mut p.state, dt),
            _ => p.implicit.step(&mesh, &loads, &mut p.state, dt),
        }?;
        p.force = [f.x, f.y, f.z];
        p.contact = match p.probe.contact() {
            Some(c) => [c.point.x, c.point.y, c.point.z, 1.0],
            None => [0.0; 4],
        };
        p.coupled.clear();
        for i in p.probe.coupled() {
            let _ = p.coupled.push(i as u32);
        }
        Ok::<(), Error>(())
    })();
    match ran {
        Ok(()) => 0,
        Err(e) => {
            p.force = [0.0; 3];
            p.contact = [0.0; 4];
            p.coupled.clear();
            if let Some(good) = p.good {
                let _ = p.set_up(good);
            }
            p.say(format_args!("{e}; set up again"));
            1
        }
    }
}

/// The scripted press: the haptic scenario's [`haptic::TICKS`] ticks of proxy contact under
/// position Verlet, as the host and the firmware run it. Its device forces go to
/// `sm_press_forces` (x, y, z a tick); 1 when it ran, 0 when it failed.
#[no_mangle]
pub extern "C" fn sm_press() -> u32 {
    let p = page();
    let mut k = 0;
    let forces = &mut p.forces;
    let ran = haptic::proxy_forces(&mut p.press, 0, |f| {
        if let Some(w) = forces.get_mut(k..k + 3) {
            w.copy_from_slice(&[f.x, f.y, f.z]);
        }
        k += 3;
    });
    ran.is_ok() as u32
}

/// The scripted press's forces (N): `3 sm_press_ticks()` floats.
#[no_mangle]
pub extern "C" fn sm_press_forces() -> *const f32 {
    page().forces.as_ptr()
}

/// Ticks of the scripted press.
#[no_mangle]
pub extern "C" fn sm_press_ticks() -> u32 {
    haptic::TICKS
}

/// The node positions (m): x, y, z a node, `sm_nodes()` nodes.
#[no_mangle]
pub extern "C" fn sm_positions() -> *const f32 {
    page().state.positions().as_ptr() as *const f32
}

/// Nodes of the lobe.
#[no_mangle]
pub extern "C" fn sm_nodes() -> u32 {
    N as u32
}

/// The boundary's triangles, three node indices each, wound outward.
#[no_mangle]
pub extern "C" fn sm_triangles() -> *const u16 {
    lobe::BOUNDARY.as_ptr() as *const u16
}

/// Boundary triangles.
#[no_mangle]
pub extern "C" fn sm_triangle_count() -> u32 {
    lobe::TRIANGLES as u32
}

/// The last tick's device force (N): x, y, z.
#[no_mangle]
pub extern "C" fn sm_force() -> *const f32 {
    page().force.as_ptr()
}

/// The proxy's contact point (m) and 1 in contact (0 out).
#[no_mangle]
pub extern "C" fn sm_contact() -> *const f32 {
    page().contact.as_ptr()
}

/// The nodes the last tick coupled (the contact patch): `sm_coupled_len()` of them.
#[no_mangle]
pub extern "C" fn sm_coupled() -> *const u32 {
    page().coupled.as_ptr()
}

/// How many nodes the last tick coupled.
#[no_mangle]
pub extern "C" fn sm_coupled_len() -> u32 {
    page().coupled.len() as u32
}

/// The coupling in use and the ceiling at the step (N/m): two floats.
#[no_mangle]
pub extern "C" fn sm_coupling() -> *const f32 {
    page().coupling.as_ptr()
}

/// The last refusal or error, in the kernel's words (UTF-8, `sm_text_len()` bytes).
#[no_mangle]
pub extern "C" fn sm_text() -> *const u8 {
    page().text.as_ptr()
}

/// Bytes of the text; 0 when the last call was taken.
#[no_mangle]
pub extern "C" fn sm_text_len() -> u32 {
    page().text.len() as u32
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    core::arch::wasm32::unreachable()
}
