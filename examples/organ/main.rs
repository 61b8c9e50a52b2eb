//! An organ from gmsh to the motors: `organ.geo` meshed by gmsh, baked with its held skin
//! pinned, pressed at 1 kHz through the proxy on its surface and the device port; the force
//! is what a firmware hands to the motors. Its firmware twin, `examples/stm32f405-organ`,
//! prints the same lines on the chip.
//!
//! `cargo run --release --example organ`

use springmesh::contact::Boundary;
use springmesh::{
    stability, Integrator, Loads, PositionVerlet, Probe, ProbeSettings, State, Tool, Vec3,
};

/// `bake --gmsh organ.msh --scale 0.001 --material liver --pin-group held --out organ.rs`
mod organ;

/// The haptic tick and the mesh step (s): 1 kHz.
const DT: f32 = 1.0e-3;
/// The tool's tip radius (m).
const RADIUS: f32 = 0.004;

fn main() -> Result<(), springmesh::Error> {
    let mesh = organ::MESH.mesh()?;
    let surface = Boundary::new(&organ::BOUNDARY, &organ::BOUNDARY_NEIGHBOURS, &mesh)?;
    let mut state: State<{ organ::NODES }> = State::new();
    state.reset(&mesh)?;
    let mut gravity: Loads<0> = Loads::new();
    gravity.set_gravity(Vec3::new(0.0, 0.0, -9.81))?;
    // Half the stiffest coupling a 1 ms step holds; at most 5 N, and 0.5 N a tick.
    let k = 0.5 * stability::max_coupling_stiffness(&mesh, &mut state, DT, 0.01);
    let mut probe: Probe<16> = Probe::new();
    probe.configure(ProbeSettings::new(k, 0.01, 5.0, 0.5, DT), &mesh, &mut state)?;
    for _ in 0..2000 {
        PositionVerlet.step(&mesh, &gravity, &mut state, DT)?; // 2 s to settle
    }
    let coupling = Milli(k * 1e-3);
    println!("organ: {} nodes, coupling {coupling} N/m", organ::NODES);
    // The tool's tip from 18 mm (2 mm above the top) to 8 mm, 10 um a tick: 10 mm/s.
    for tick in 0..=1000 {
        let tip = 0.018 - 1.0e-5 * tick as f32;
        let tool = Tool::new(Vec3::new(0.0, 0.0, tip + RADIUS), RADIUS);
        let force = probe.surface_tick(&mesh, &surface, &state, tool)?;
        // A firmware maps `force` (N) through the device's Jacobian to motor torques here.
        PositionVerlet.step(&mesh, &(&gravity, &probe), &mut state, DT)?;
        if tick % 100 == 0 {
            println!("tip at {} mm: force {} mN up", Milli(tip), Milli(force.z));
        }
    }
    Ok(())
}

/// A quantity in thousandths of its unit, to 3 decimals, rounded as the firmware twin
/// rounds it (which has no f32 formatting).
struct Milli(f32);

impl std::fmt::Display for Milli {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0 * 1.0e6;
        let n = if x < 0.0 { x - 0.5 } else { x + 0.5 } as i64;
        let sign = if n < 0 { "-" } else { "" };
        write!(f, "{sign}{}.{:03}", n.abs() / 1000, n.abs() % 1000)
    }
}
