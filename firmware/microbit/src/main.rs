//! springmesh's fixed-point kernel on a Cortex-M0 (the BBC micro:bit's nRF51822: no FPU,
//! 256 KiB of flash, 16 KiB of RAM), under QEMU's microbit machine in CI. It prints the
//! fixed-point golden hashes (the host's `fixed_*` rows), then counts one step of each
//! fixed-point integrator on four meshes between the markers `count_begin` and `count_end`
//! (QEMU's instruction-counting plugin logs their hits; `count.sh` pairs and fits them), the
//! peak stack of a step (painted), and a haptic run: the f32 probe pressing the liver box, its
//! forces handed to the fixed-point step (`haptic.rs`), one of its ticks counted.
//!
//! `cargo qemu` in this folder (needs qemu-system-arm); `cargo run --release` on the board.
#![no_std]
#![no_main]

use panic_halt as _;

mod haptic;
mod timing;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use springmesh_scenarios::fixed_golden::{self, FixedScenario};
use springmesh_scenarios::markers::{count_begin, count_end};
use springmesh_scenarios::stack;

#[entry]
fn main() -> ! {
    static mut SCENARIO: FixedScenario = FixedScenario::new();
    static mut HAPTIC: haptic::Haptic = haptic::Haptic::new();
    let sc = SCENARIO;
    let mut failures = 0u32;
    for (name, method) in fixed_golden::METHODS {
        match fixed_golden::square(sc, method) {
            Ok(h) => hprintln!("hash fixed_square {} {:016x}", name, h),
            Err(_) => failures += 1,
        }
    }
    for (name, method) in fixed_golden::METHODS {
        match fixed_golden::tet(sc, method) {
            Ok(h) => hprintln!("hash fixed_tet {} {:016x}", name, h),
            Err(_) => failures += 1,
        }
    }

    hprintln!("count empty");
    count_begin();
    count_end();
    for (m, mesh_name) in timing::NAMES.iter().enumerate() {
        for (name, method) in fixed_golden::METHODS {
            let ready = timing::build(m, &mut sc.buffer).and_then(|_| {
                sc.fixed.convert(
                    &sc.buffer.mesh(),
                    timing::dt(m),
                    springmesh::Vec3::new(0.0, -9.81, 0.0),
                )
            });
            let mesh = sc.fixed.mesh();
            if ready.and_then(|_| sc.state.reset(&mesh)).is_err() {
                failures += 1;
                continue;
            }
            for (pass, warm) in [3usize, 10].into_iter().enumerate() {
                for _ in 0..warm {
                    let _ = method.step(&mesh, &[], &mut sc.state);
                }
                hprintln!(
                    "count mesh {} nodes {} springs {} {} pass {}",
                    mesh_name,
                    mesh.node_count(),
                    mesh.spring_count(),
                    name,
                    pass
                );
                count_begin();
                let ok = method.step(&mesh, &[], &mut sc.state).is_ok();
                count_end();
                failures += !ok as u32;
            }
            if pass_stack(m, method, sc) {
                failures += 1;
            }
        }
    }
    // One tick counted: the 10th (the tool in contact).
    let mut tick = 0u32;
    let (result, used) = stack::measure(|| {
        HAPTIC.run(sc, |begin| {
            if tick == 10 {
                if begin {
                    hprintln!("count haptic tick nodes 36 springs 139 position_verlet");
                    count_begin();
                } else {
                    count_end();
                }
            }
            if !begin {
                tick += 1;
            }
        })
    });
    hprintln!("stack haptic run {} bytes", used);
    match result {
        Ok(r) => hprintln!(
            "haptic: {} ticks of 1 ms, peak device force {} uN, largest displacement {} um",
            r.ticks,
            r.peak_force,
            r.moved
        ),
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

/// Prints the peak stack of one step of `method` on the last mesh; true on a failed step.
fn pass_stack(m: usize, method: springmesh::fixed::Method, sc: &mut FixedScenario) -> bool {
    if m + 1 != timing::NAMES.len() {
        return false;
    }
    let mesh = sc.fixed.mesh();
    let (r, used) = stack::measure(|| method.step(&mesh, &[], &mut sc.state));
    hprintln!("stack step {:?} {} bytes", method, used);
    r.is_err()
}
