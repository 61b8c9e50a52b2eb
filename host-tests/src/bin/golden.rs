//! Prints the golden hashes of every scenario and integrator, in the format the firmware
//! prints and `host-tests/golden/hashes.txt` holds.
//!
//! Regenerate after a deliberate change of results:
//! `cargo run -q -p springmesh-host-tests --bin golden > host-tests/golden/hashes.txt`

use springmesh::port::Controller;
use springmesh_host_tests::device::Rig;
use springmesh_host_tests::fixed_golden::{self, FixedScenario};
use springmesh_host_tests::golden::{
    self, ContactScenario, LobeScenario, SquareScenario, TetScenario, METHODS,
};
use springmesh_host_tests::haptic::{self, Haptic};
use springmesh_host_tests::stiff;
use springmesh_host_tests::surface::Lobe;

/// Prints the golden hashes of every scenario and integrator, as host-tests/golden/hashes.txt holds them.
#[derive(clap::Parser)]
struct Args {}

fn main() {
    let Args {} = springmesh_host_tests::parse_args();
    let mut sq: Box<SquareScenario> = Box::default();
    let mut te: Box<TetScenario> = Box::default();
    let mut lobe: Box<LobeScenario> = Box::default();
    for (k, name) in METHODS.iter().enumerate() {
        let h = golden::square(&mut sq, k).expect("square scenario failed");
        println!("hash square {name} {h:016x}");
    }
    for (k, name) in METHODS.iter().enumerate() {
        let h = golden::tet(&mut te, k).expect("tetrahedral scenario failed");
        println!("hash tet {name} {h:016x}");
    }
    for (k, name) in METHODS.iter().enumerate() {
        let h = golden::volume(&mut te, k).expect("volume scenario failed");
        println!("hash volume {name} {h:016x}");
    }
    for (k, name) in METHODS.iter().enumerate() {
        let h = golden::volume_undamped(&mut te, k).expect("undamped volume scenario failed");
        println!("hash volume-undamped {name} {h:016x}");
    }
    for (k, name) in METHODS.iter().enumerate() {
        let h = golden::lobe(&mut lobe, k).expect("lobe scenario failed");
        println!("hash lobe {name} {h:016x}");
    }
    let mut contact: Box<ContactScenario> = Box::default();
    for (k, name) in METHODS.iter().enumerate() {
        let h = golden::contact(&mut contact, k).expect("contact scenario failed");
        println!("hash contact {name} {h:016x}");
    }
    let mut h: Box<Haptic> = Box::default();
    for (scenario, touch) in haptic::TOUCHES {
        for (k, name) in haptic::METHODS.iter().enumerate() {
            let hash = haptic::run_touching(&mut h, k, touch).expect("haptic scenario failed");
            println!("hash {scenario} {name} {hash:016x}");
        }
    }
    let forces = haptic::proxy_forces(&mut h, 0, |_| ()).expect("proxy scenario failed");
    println!("hash proxy_forces {} {forces:016x}", haptic::METHODS[0]);
    let mut st: Box<stiff::Stiff> = Box::default();
    let (hash, _) = stiff::run(&mut st).expect("stiff scenario failed");
    println!("hash stiff implicit_euler {hash:016x}");
    let (hash, _) = stiff::run_two_rate(&mut st).expect("two-rate scenario failed");
    println!("hash stiff two_rate {hash:016x}");
    let (hash, _) = stiff::run_pipelined(&mut st).expect("pipelined scenario failed");
    println!("hash stiff pipelined {hash:016x}");
    let mut fx: Box<FixedScenario> = Box::default();
    for (name, method) in fixed_golden::METHODS {
        let h = fixed_golden::square(&mut fx, method).expect("fixed square scenario failed");
        println!("hash fixed_square {name} {h:016x}");
    }
    for (name, method) in fixed_golden::METHODS {
        let h = fixed_golden::tet(&mut fx, method).expect("fixed tetrahedral scenario failed");
        println!("hash fixed_tet {name} {h:016x}");
    }
    // The device port, closed through the simulated device and hand (host only: the device
    // is integrated in f64): the passivity tests' let-go, controller off and on.
    let lobe = Lobe::new();
    for (name, controller) in [
        ("let_go_off", Controller::Off),
        ("let_go_on", Controller::On),
    ] {
        let (_, trace) = Rig::let_go(&lobe, controller);
        println!("hash port {name} {:016x}", trace.hash());
    }
}
