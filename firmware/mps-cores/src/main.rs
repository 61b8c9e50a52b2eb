//! The explicit steps counted on every Cortex-M core of QEMU's MPS boards: the Cortex-M4F
//! (`mps2-an386`), M7 (`mps2-an500`), M33 (`mps2-an505`) and M55 (`mps3-an547`).
//!
//! On the six timing meshes of the mps2-an386 firmware (1.0 to 5.3 springs a node) every
//! explicit integrator steps 3 times, then once counted, then 10 more and once counted again;
//! then the haptic scenario of the STM32F405 firmware (the coarse baked lobe, the probe
//! pressing) ticks 3 times and its step and a whole tick (touch and step) are counted; last,
//! the stiff scenario's implicit step (the coarse lobe at 30 kPa with the volume terms, 10 ms,
//! its 2 kN/m coupling in the solve) is counted after 3 and after 13 steps, then the local
//! contact model it leaves the device's loop and a tick of that loop (`HapticLoop`) on it.
//! Before each counted call the firmware prints a line naming it; the call runs between the
//! markers `count_begin` and `count_end` (`scenarios/src/markers.rs`), whose hits QEMU's instruction-counting plugin
//! logs (`host-tests/tools/qemu-insn-count`); `count.sh` pairs the two and fits.
//! Without the plugin it runs as a plain check that every step succeeds on that core.
#![no_std]
#![no_main]

use panic_halt as _;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use springmesh::haptic_loop::{HapticLoop, HapticSettings};
use springmesh::mesh::SquareMesh;
use springmesh::port::PortSettings;
use springmesh_scenarios::golden::{self, Scenario};
use springmesh_scenarios::haptic::{self, Haptic};
use springmesh_scenarios::markers::counted;
use springmesh_scenarios::stiff::{self, Stiff};
use springmesh_scenarios::{timing, timing_mesh};

/// Storage for every timing mesh: the 40 x 20 square's nodes and springs, the box's
/// tetrahedra.
const BIG: SquareMesh = timing_mesh::mesh(40, 20);
type Timing =
    Scenario<{ BIG.node_count() }, { BIG.spring_count() }, { timing::BOX.tetrahedron_count() }>;

/// The device's loop at the two rates: 1 kHz, a 5 N limit, a 0.5 N slew.
const DEVICE: HapticSettings = HapticSettings {
    dt: 1.0e-3,
    max_force: 5.0,
    max_slew: 0.5,
};

/// The explicit integrators, as indices into `golden::METHODS`.
const EXPLICIT: [usize; 6] = [0, 1, 2, 3, 7, 8];

#[entry]
fn main() -> ! {
    static mut TIMING: Timing = Timing::new();
    static mut HAPTIC: Haptic = Haptic::new();
    static mut STIFF: Stiff = Stiff::new();
    let t = TIMING;
    let mut failures = 0u32;
    // The markers back to back: their own instructions, which `pair.py` takes off the rest.
    hprintln!("count empty");
    counted(|| ());
    for (m, mesh_name) in timing::NAMES.iter().enumerate() {
        for &k in EXPLICIT.iter() {
            if timing::set_up(m, &springmesh::Material::LIVER, t).is_err() {
                failures += 1;
                continue;
            }
            let view = t.buffer.mesh();
            let integ = t.suite.get(k);
            let dt = timing::dt(m);
            for (pass, warm) in [3usize, 10].into_iter().enumerate() {
                for _ in 0..warm {
                    let _ = integ.step(&view, &t.loads, &mut t.state, dt);
                }
                hprintln!(
                    "count mesh {} nodes {} springs {} {} pass {}",
                    mesh_name,
                    view.node_count(),
                    view.spring_count(),
                    golden::METHODS[k],
                    pass
                );
                let ok = counted(|| integ.step(&view, &t.loads, &mut t.state, dt)).is_ok();
                failures += !ok as u32;
            }
        }
    }
    match haptic::lobe_coarse::MESH.mesh() {
        Ok(mesh) => {
            for (k, name) in haptic::METHODS.iter().enumerate() {
                let mut ok = HAPTIC.set_up(&mesh, k).is_ok();
                for tick in 0..3 {
                    ok &= HAPTIC.touch(&mesh, tick).is_ok() && HAPTIC.step(&mesh).is_ok();
                }
                let (n, s) = (mesh.node_count(), mesh.spring_count());
                hprintln!("count haptic step nodes {} springs {} {}", n, s, name);
                ok &= counted(|| HAPTIC.step(&mesh)).is_ok();
                hprintln!("count haptic tick nodes {} springs {} {}", n, s, name);
                ok &= counted(|| HAPTIC.touch(&mesh, 4).is_ok() && HAPTIC.step(&mesh).is_ok());
                failures += !ok as u32;
            }
        }
        Err(_) => failures += 1,
    }
    match stiff::lobe_stiff::MESH.mesh() {
        Ok(mesh) => {
            let st = STIFF;
            let mut ok = st.set_up(&mesh).is_ok();
            let (n, s, t) = (
                mesh.node_count(),
                mesh.spring_count(),
                mesh.tetrahedra().len(),
            );
            let mut k = 0;
            for (pass, warm) in [3u32, 10].into_iter().enumerate() {
                for _ in 0..warm {
                    ok &= st.touch(&mesh, k).is_ok() && st.step(&mesh).is_ok();
                    k += 1;
                }
                ok &= st.touch(&mesh, k).is_ok();
                k += 1;
                hprintln!(
                    "count stiff step nodes {} springs {} tetrahedra {} implicit_euler pass {}",
                    n,
                    s,
                    t,
                    pass
                );
                ok &= counted(|| st.step(&mesh)).is_ok();
            }
            // The two rates: the model a step leaves, and a device tick on it.
            hprintln!("count haptic model nodes {} springs {} local_contact", n, s);
            let model = counted(|| st.local_model(&mesh));
            ok &= model.is_ok();
            let mut device = HapticLoop::new(DEVICE, PortSettings::DEFAULT);
            if let (Ok(model), Ok(device)) = (model, &mut device) {
                device.set_model(model);
                for j in 0..2 {
                    ok &= device.tick(Stiff::tool(k + j)).is_ok();
                }
                hprintln!("count haptic tick nodes {} springs {} haptic_loop", n, s);
                ok &= counted(|| device.tick(Stiff::tool(k + 2))).is_ok();
            } else {
                ok = false;
            }
            failures += !ok as u32;
        }
        Err(_) => failures += 1,
    }
    hprintln!("done, {} failures", failures);
    debug::exit(if failures == 0 {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}
