//! Determinism: every scenario and integrator reproduces the checked-in golden hash, the same
//! one the firmware prints under QEMU (`firmware/mps2-an386`). The hashes are those of the
//! correctly rounded square root (libm on the host, VSQRT on the chip): the micromath backend's
//! Newton-refined root differs in the last bits, so this file runs with `libm` only.
#![cfg(feature = "libm")]

use springmesh::port::Controller;
use springmesh_host_tests::device::Rig;
use springmesh_host_tests::fixed_golden::{self, FixedScenario};
use springmesh_host_tests::golden::{
    self, ContactScenario, LobeScenario, SquareScenario, TetScenario, METHODS,
};
use springmesh_host_tests::haptic::{self, Haptic};
use springmesh_host_tests::stiff;
use springmesh_host_tests::surface::Lobe;

fn checked_in() -> Vec<(String, String, String)> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/golden/hashes.txt");
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            assert_eq!(f[0], "hash", "{l}");
            (f[1].to_string(), f[2].to_string(), f[3].to_string())
        })
        .collect()
}

#[test]
fn golden_hashes_match_bit_for_bit() {
    let want = checked_in();
    assert_eq!(
        want.len(),
        6 * METHODS.len()
            + haptic::TOUCHES.len() * haptic::METHODS.len()
            + 2 * fixed_golden::METHODS.len()
            + 6
    );
    // Each run must reproduce its line, and must have moved the mesh (a hash of a state at
    // rest would prove nothing about the integrator).
    let check = |scenario: &str, name: &str, hash: u64, moved: f32, at_least: f32| {
        let h = format!("{hash:016x}");
        let line = (scenario.to_string(), name.to_string(), h.clone());
        assert!(want.contains(&line), "{scenario} {name} {h}");
        assert!(moved > at_least, "{scenario} {name} did not move");
    };
    let mut sq: Box<SquareScenario> = Box::default();
    let mut te: Box<TetScenario> = Box::default();
    let mut lobe: Box<LobeScenario> = Box::default();
    let mut contact: Box<ContactScenario> = Box::default();
    let lobe_mesh = golden::lobe::MESH.mesh().unwrap();
    for (k, name) in METHODS.iter().enumerate() {
        let h = golden::contact(&mut contact, k).unwrap();
        check(
            "contact",
            name,
            h,
            contact.state.max_displacement(&contact.buffer.mesh()),
            1.0e-5,
        );
        let h = golden::square(&mut sq, k).unwrap();
        check(
            "square",
            name,
            h,
            sq.state.max_displacement(&sq.buffer.mesh()),
            1.0e-5,
        );
        let h = golden::tet(&mut te, k).unwrap();
        check(
            "tet",
            name,
            h,
            te.state.max_displacement(&te.buffer.mesh()),
            1.0e-7,
        );
        let h = golden::volume(&mut te, k).unwrap();
        check(
            "volume",
            name,
            h,
            te.state.max_displacement(&te.buffer.mesh()),
            1.0e-7,
        );
        assert!(te.buffer.mesh().has_volume_terms());
        assert!(te.buffer.mesh().has_volume_dampers());
        let h = golden::volume_undamped(&mut te, k).unwrap();
        check(
            "volume-undamped",
            name,
            h,
            te.state.max_displacement(&te.buffer.mesh()),
            1.0e-7,
        );
        assert!(te.buffer.mesh().has_volume_terms());
        assert!(!te.buffer.mesh().has_volume_dampers());
        let h = golden::lobe(&mut lobe, k).unwrap();
        check(
            "lobe",
            name,
            h,
            lobe.state.max_displacement(&lobe_mesh),
            1.0e-9,
        );
    }
    let mut h: Box<Haptic> = Box::default();
    let mesh = haptic::lobe_coarse::MESH.mesh().unwrap();
    // The proxy scenario's device forces, which the browser page reproduces: it pushed.
    let mut peak = 0.0f32;
    let hash = haptic::proxy_forces(&mut h, 0, |f| peak = peak.max(f.length())).unwrap();
    check("proxy_forces", haptic::METHODS[0], hash, peak, 0.01);
    // Real tissue through 2 kN/m, 4 mm in: pressing with newtons, not millinewtons.
    let mut st: Box<stiff::Stiff> = Box::default();
    let (hash, force) = stiff::run(&mut st).unwrap();
    check("stiff", "implicit_euler", hash, force.z, 1.0);
    // The same at two rates: the device at 1 kHz on each step's local model.
    let (hash, force) = stiff::run_two_rate(&mut st).unwrap();
    check("stiff", "two_rate", hash, force.z, 1.0);
    // The two tasks' schedule, the mesh a period behind the device.
    let (hash, force) = stiff::run_pipelined(&mut st).unwrap();
    check("stiff", "pipelined", hash, force.z, 1.0);
    for (scenario, touch) in haptic::TOUCHES {
        for (k, name) in haptic::METHODS.iter().enumerate() {
            let hash = haptic::run_touching(&mut h, k, touch).unwrap();
            // The run ends 4 mm into a press: the top is pushed in by millimetres.
            check(
                scenario,
                name,
                hash,
                h.state.max_displacement(&mesh),
                1.0e-3,
            );
        }
    }
    // The fixed-point rows: integer arithmetic, the same bits on every machine.
    let mut fx: Box<FixedScenario> = Box::default();
    for (name, method) in fixed_golden::METHODS {
        let hash = fixed_golden::square(&mut fx, method).unwrap();
        let moved = fx.state.max_displacement(&fx.fixed.mesh());
        check("fixed_square", name, hash, moved, 1.0e-5);
        let hash = fixed_golden::tet(&mut fx, method).unwrap();
        let moved = fx.state.max_displacement(&fx.fixed.mesh());
        check("fixed_tet", name, hash, moved, 1.0e-7);
    }
    // The device port's rows: the let-go, controller off and on. Each must have moved the
    // device, and the two must differ (the controller acted).
    let lobe = Lobe::new();
    let mut port = Vec::new();
    for (name, controller) in [
        ("let_go_off", Controller::Off),
        ("let_go_on", Controller::On),
    ] {
        let (_, trace) = Rig::let_go(&lobe, controller);
        let z: Vec<f64> = trace.position.iter().map(|p| p[2]).collect();
        let moved = z.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - z.iter().cloned().fold(f64::INFINITY, f64::min);
        check("port", name, trace.hash(), moved as f32, 1.0e-3);
        port.push(trace.hash());
    }
    assert_ne!(port[0], port[1]);
}

/// The haptic scenario is the loop it claims: every tick's touch and step succeed, the probe
/// pushes (a device force at the deepest press, none clear of the surface), the
/// force stays within its limit, and the refined lengths follow the exact run's motion.
#[test]
fn haptic_scenario_presses_the_lobe() {
    let mesh = haptic::lobe_coarse::MESH.mesh().unwrap();
    for (scenario, touch) in haptic::TOUCHES {
        presses_the_lobe(&mesh, scenario, touch);
    }
}

fn presses_the_lobe(mesh: &springmesh::mesh::Mesh<'_>, scenario: &str, touch: haptic::Touch) {
    let mut tops = [0.0f32; 2];
    for (method, top) in tops.iter_mut().enumerate() {
        let mut h: Box<Haptic> = Box::default();
        h.set_up_touching(mesh, method, touch).unwrap();
        let (mut deepest, mut clear) = (0.0f32, 0.0f32);
        for k in 0..haptic::TICKS {
            let f = h.touch(mesh, k).unwrap().length();
            assert!(f <= 5.0, "tick {k}: {f} N");
            match k % haptic::PRESS_TICKS {
                16 => deepest = deepest.max(f),
                0 => clear = clear.max(f),
                _ => {}
            }
            h.step(mesh).unwrap();
        }
        *top = h.state.max_displacement(mesh);
        let name = haptic::METHODS[method];
        println!(
            "{scenario} {name}: deepest press {deepest} N, clear of it {clear} N, moved {top} m"
        );
        assert!(deepest > 0.04, "{name} deepest press {deepest} N");
        assert!(clear < 0.02 * deepest, "{name} clear {clear} N");
    }
    // Within 5%: over a thousand steps the probe's contact set switches at slightly other
    // ticks, so the runs part by more than one step's force difference (1e-5, --test refined).
    assert!((tops[0] - tops[1]).abs() < 0.05 * tops[0], "{tops:?}");
}

#[test]
fn golden_hash_sees_a_one_ulp_change() {
    let mut a: Box<SquareScenario> = Box::default();
    golden::square_setup(&mut a).unwrap();
    let mut b = a.state.clone();
    let p = b.positions()[7];
    b.set_position(
        7,
        springmesh::Vec3::new(f32::from_bits(p.x.to_bits() + 1), p.y, p.z),
    )
    .unwrap();
    assert_ne!(golden::hash(&a.state), golden::hash(&b));
}

#[test]
fn golden_settings_are_valid() {
    // The firmware's with_integrator loops forever on invalid settings instead of panicking.
    assert!(golden::NEWTON.validate().is_ok());
    assert!(springmesh::PbdSettings::default().validate().is_ok());
    assert!(springmesh::Xpbd::<4, 4>::with_iterations(10).is_ok());
}

#[test]
fn golden_settings_constructors_say_what_the_fields_say() {
    let n = springmesh::NewtonSettings::new(2, 20);
    assert_eq!((n.newton_iterations, n.cg_iterations), (2, 20));
    assert_eq!(n.termination, golden::NEWTON.termination);
    let p = springmesh::PbdSettings::new(5, 0.1, 0.2, 0.3);
    assert_eq!((p.iterations, p.compress), (5, 0.2));
    assert!(p.validate().is_ok());
}

/// The contact scenario runs the repulsive spring loop on both sides of its switch: at the
/// start some repulsive springs push (shorter than rest) and some are slack, so a bug in
/// either branch moves the golden hash.
#[test]
fn contact_scenario_has_active_and_slack_repulsive_springs() {
    let mut sc: Box<ContactScenario> = Box::default();
    golden::contact_setup(&mut sc).unwrap();
    let mesh = sc.buffer.mesh();
    let x = sc.state.positions();
    let (_, repulsive) = mesh.spring_runs();
    let active = repulsive
        .iter()
        .filter(|s| (x[s.j() as usize] - x[s.i() as usize]).length() < s.rest_length())
        .count();
    assert!(
        active > 0 && active < repulsive.len(),
        "{active} of {}",
        repulsive.len()
    );
}
