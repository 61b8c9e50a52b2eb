//! The haptic probe: bounded, stable, equal and opposite, safe on bad input.

use springmesh::mesh::{SpringParams, SquareMesh};
use springmesh::port::{Controller, PortSettings};
use springmesh::{Error, Mode, Model, Param, PositionVerlet, Probe, ProbeSettings, Tool, Vec3};
use springmesh_host_tests::static_solve;

const SHEET: SquareMesh = SquareMesh::uniform(
    11,
    5,
    0.01,
    0.05,
    SpringParams {
        stiffness: 100.0,
        damping: 0.5,
    },
);
type Sheet = Model<{ SHEET.node_count() }, { SHEET.spring_count() }>;
const DT: f32 = 1.0e-4;

fn sheet() -> Box<Sheet> {
    let mut m: Box<Sheet> = Box::new(Model::new());
    SHEET.build(&mut *m.edit()).unwrap();
    SHEET.pin_left_edge(&mut *m.edit()).unwrap();
    m
}

fn settings(k: f32) -> ProbeSettings {
    ProbeSettings {
        stiffness: k,
        damping: 0.05,
        max_force: 5.0,
        max_slew: 0.05,
        dt: DT,
        device_dt: DT,
    }
}

/// Marsaglia's 32-bit xorshift from `seed`: the same inputs on every run.
fn xorshift(mut seed: u32) -> impl FnMut() -> u32 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        seed
    }
}

/// The right edge's middle node, and the tool that just touches it from the right.
fn target() -> (u16, Vec3) {
    let node = SHEET.node(SHEET.columns - 1, SHEET.rows / 2).unwrap();
    (node, Vec3::new(0.1, 0.02, 0.0))
}

#[test]
fn probe_slow_press_slope_matches_the_static_stiffness_at_the_node() {
    let mut m = sheet();
    let (node, surface) = target();
    // Independent: the linear static response to a unit force along -x at the node.
    m.set_force(node, Vec3::new(-1.0, 0.0, 0.0)).unwrap();
    let k_static = 1.0 / static_solve(&*m)[node as usize][0].abs();
    m.clear_forces();
    let mut probe: Probe<8> = m.new_probe(settings(2000.0)).unwrap();
    let r = 0.004;
    // Press 1.5 mm over 3 s (quasi-static against a first mode of tens of rad/s).
    let steps = 30_000;
    let mut samples = Vec::new();
    for k in 0..steps {
        let depth = 0.0015 * k as f32 / steps as f32;
        let tool = Tool {
            position: surface + Vec3::new(r - depth, 0.0, 0.0),
            radius: r,
        };
        let f = probe.tick(&m.mesh(), m.state(), tool).unwrap();
        m.step_with(&mut PositionVerlet, &probe, DT).unwrap();
        if k % 500 == 0 && k > steps / 5 {
            let u = m.rest_positions()[node as usize].x - m.positions()[node as usize].x;
            samples.push((u as f64, f.x as f64));
        }
    }
    let slope = springmesh_host_tests::slope(&samples);
    println!("probe slope {slope:.2} N/m, static stiffness {k_static:.2} N/m");
    assert!(
        (slope - k_static).abs() <= 0.05 * k_static,
        "slope {slope} against {k_static}"
    );
}

#[test]
fn probe_force_never_exceeds_the_limit_nor_the_slew_under_violent_motion() {
    // With the port's controller off the motion drives the force to the limit; with it on
    // (the default) the damper the jumps call for stays within the same limits.
    for controller in [Controller::Off, Controller::On] {
        let mut m = sheet();
        let s = ProbeSettings {
            max_force: 1.0,
            max_slew: 0.05,
            ..settings(2000.0)
        };
        let mut probe: Probe<16> = m.new_probe(s).unwrap();
        probe
            .set_port(PortSettings {
                controller,
                ..PortSettings::DEFAULT
            })
            .unwrap();
        let (_, surface) = target();
        let mut prev = Vec3::ZERO;
        let mut peak = 0.0f32;
        let mut seed = 12345u32;
        let mut rnd = || {
            seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12345);
            (seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5
        };
        for k in 0..5000 {
            // Jumps of up to 2 cm, deep into the sheet, every few ticks.
            let jump = if k % 7 == 0 { 0.02 } else { 0.002 };
            let p = surface + Vec3::new(-0.01 + jump * rnd(), jump * rnd(), 0.0);
            let f = probe
                .tick(
                    &m.mesh(),
                    m.state(),
                    Tool {
                        position: p,
                        radius: 0.006,
                    },
                )
                .unwrap();
            assert!(
                f.length() <= s.max_force * (1.0 + 1e-6),
                "{controller:?} tick {k}: |F| = {}",
                f.length()
            );
            assert!(
                (f - prev).length() <= s.max_slew * (1.0 + 1e-5) + 1e-7,
                "{controller:?} tick {k}: slew {}",
                (f - prev).length()
            );
            peak = peak.max(f.length());
            prev = f;
            m.step_with(&mut PositionVerlet, &probe, DT).unwrap();
        }
        println!("{controller:?}: peak {peak} N");
        if controller == Controller::Off {
            // The limits bound a motion that wants more.
            assert!(peak > 0.99 * s.max_force, "peak {peak}");
        }
    }
}

#[test]
fn probe_device_and_mesh_forces_sum_to_zero_every_tick() {
    let mut m = sheet();
    let mut probe: Probe<16> = m.new_probe(settings(2000.0)).unwrap();
    let (_, surface) = target();
    let mut coupled_ticks = 0;
    for k in 0..3000 {
        let t = k as f32 * DT;
        let p = surface
            + Vec3::new(
                0.002 - 0.006 * (t * 5.0).sin().abs(),
                0.004 * (t * 3.0).sin(),
                0.0,
            );
        let f = probe
            .tick(
                &m.mesh(),
                m.state(),
                Tool {
                    position: p,
                    radius: 0.005,
                },
            )
            .unwrap();
        // The mesh feels the coupling; the port's damper is between the device and the ground.
        let on_mesh = probe.mesh_forces().fold(Vec3::ZERO, |a, (_, f)| a + f);
        let c = probe.coupling_force();
        assert!(
            (on_mesh + c).length() <= 1e-5 * c.length().max(1e-3),
            "tick {k}: {on_mesh:?} + {c:?}"
        );
        assert!(f.length() <= probe.settings().max_force, "tick {k}: {f:?}");
        if probe.coupled().count() > 0 {
            coupled_ticks += 1;
        }
        m.step_with(&mut PositionVerlet, &probe, DT).unwrap();
    }
    assert!(coupled_ticks > 500);
}

#[test]
fn probe_bad_input_gives_zero_force_and_an_error_and_the_next_tick_works() {
    let mut m = sheet();
    let mut probe: Probe<8> = m.new_probe(settings(2000.0)).unwrap();
    let (_, surface) = target();
    let press = Tool {
        position: surface + Vec3::new(0.002, 0.0, 0.0),
        radius: 0.004,
    };
    // Press until the device feels it (the slew limit ramps the force up).
    for _ in 0..200 {
        probe.tick(&m.mesh(), m.state(), press).unwrap();
        m.step_with(&mut PositionVerlet, &probe, DT).unwrap();
        if probe.force().length() > 0.04 {
            break;
        }
    }
    assert!(probe.force().length() > 0.04, "{:?}", probe.force());
    let nan = Tool {
        position: Vec3::new(f32::NAN, 0.0, 0.0),
        radius: 0.004,
    };
    assert_eq!(
        probe.tick(&m.mesh(), m.state(), nan),
        Err(Error::NonFinite(Param::Position))
    );
    assert_eq!(probe.force(), Vec3::ZERO);
    assert!(
        probe.mesh_forces().all(|(_, f)| f == Vec3::ZERO),
        "mesh keeps probe forces"
    );
    let flat = Tool {
        position: press.position,
        radius: 0.0,
    };
    assert_eq!(
        probe.tick(&m.mesh(), m.state(), flat),
        Err(Error::NonPositive(Param::Radius))
    );
    assert_eq!(probe.force(), Vec3::ZERO);
    // The next valid tick couples again (from zero, within the slew).
    let f = probe.tick(&m.mesh(), m.state(), press).unwrap();
    assert!(f.length() > 0.0 && f.length() <= 0.05 + 1e-6);
    // Configuration errors.
    let bad = |s: ProbeSettings, m: &mut Sheet| m.new_probe::<8>(s).err();
    assert!(
        matches!(bad(settings(1.0e9), &mut m), Some(Error::CouplingTooStiff { ceiling }) if ceiling > 0.0 && ceiling < 1.0e9)
    );
    assert_eq!(
        bad(
            ProbeSettings {
                max_force: 0.0,
                ..settings(100.0)
            },
            &mut m
        ),
        Some(Error::NonPositive(Param::Limit))
    );
    assert_eq!(
        bad(
            ProbeSettings {
                max_slew: f32::NAN,
                ..settings(100.0)
            },
            &mut m
        ),
        Some(Error::NonFinite(Param::Limit))
    );
    assert_eq!(
        bad(
            ProbeSettings {
                damping: -1.0,
                ..settings(100.0)
            },
            &mut m
        ),
        Some(Error::Negative(Param::Damping))
    );
}

#[test]
fn probe_over_stiff_coupling_is_refused_and_the_bound_is_real() {
    // A lightly damped sheet: with the test sheet's dampers the damping rows dominate the
    // bound, and the Gershgorin damping estimate is loose.
    const LIGHT: SquareMesh = SquareMesh::uniform(
        11,
        5,
        0.01,
        0.05,
        SpringParams {
            stiffness: 100.0,
            damping: 0.001,
        },
    );
    let light = || {
        let mut m: Box<Sheet> = Box::new(Model::new());
        LIGHT.build(&mut *m.edit()).unwrap();
        LIGHT.pin_left_edge(&mut *m.edit()).unwrap();
        m
    };
    let mut m = light();
    let h = 2.0e-4;
    let k_max = m.max_coupling_stiffness(h, 0.0);
    assert!(k_max > 0.0);
    println!("coupling bound at {h} s: {k_max:.0} N/m");
    let s = ProbeSettings {
        damping: 0.0,
        dt: h,
        device_dt: h,
        max_force: 1e3,
        max_slew: 1e3,
        stiffness: 1.1 * k_max,
    };
    // Accepted up to COUPLING_SHARE of the bound, refused past it.
    let share = springmesh::stability::COUPLING_SHARE;
    for (k, accepted) in [
        (1.1, false),
        (0.9, false),
        (1.1 * share, false),
        (0.9 * share, true),
    ] {
        let probe = m.new_probe::<8>(ProbeSettings {
            stiffness: k * k_max,
            ..s
        });
        assert_eq!(probe.is_ok(), accepted, "{k} of the bound");
        if !accepted {
            // The refusal names the ceiling: the share of the bound.
            let Err(Error::CouplingTooStiff { ceiling }) = probe else {
                panic!("{k} of the bound: not refused by its ceiling");
            };
            assert!((ceiling / (share * k_max) - 1.0).abs() < 1e-5, "{ceiling}");
        }
    }
    // The bound is real: the coupling is a spring from the node to a kinematic point, here a
    // pinned extra node. Just under the bound Verlet stays bounded; at 3 times it diverges.
    let run = |k: f32| {
        let mut w: Box<Model<{ SHEET.node_count() + 1 }, { SHEET.spring_count() + 1 }>> =
            Box::new(Model::new());
        LIGHT.build(&mut *w.edit()).unwrap();
        LIGHT.pin_left_edge(&mut *w.edit()).unwrap();
        // The lightest node sets the bound: the free corner.
        let node = SHEET.node(SHEET.columns - 1, SHEET.rows - 1).unwrap();
        let at = w.positions()[node as usize];
        let anchor = w.add_node(at + Vec3::new(0.004, 0.0, 0.0), 1.0).unwrap();
        w.pin(anchor).unwrap();
        w.add_spring(node, anchor, k, 0.0).unwrap();
        w.set_velocity(node, Vec3::new(-0.01, 0.0, 0.0)).unwrap();
        (0..5000).all(|_| w.step(&mut PositionVerlet, h).is_ok() && w.kinetic_energy() < 1.0)
    };
    assert!(run(0.9 * k_max), "unstable under the bound");
    assert!(!run(3.0 * k_max), "stable at 3 times the bound");
}

#[test]
fn probe_grasp_holds_and_release_lets_go() {
    let mut m = sheet();
    let mut probe: Probe<8> = m.new_probe(settings(2000.0)).unwrap();
    let (node, surface) = target();
    let at = Tool {
        position: surface,
        radius: 0.004,
    };
    probe.grasp(&m.mesh(), m.state(), at).unwrap();
    assert_eq!(probe.mode(), Mode::Grasp);
    assert_eq!(probe.coupled().collect::<Vec<_>>(), vec![node]);
    // Pull the node 2 mm to the right: it follows.
    for k in 0..20_000 {
        let pull = 0.002 * (k as f32 / 5000.0).min(1.0);
        probe
            .tick(
                &m.mesh(),
                m.state(),
                Tool {
                    position: surface + Vec3::new(pull, 0.0, 0.0),
                    ..at
                },
            )
            .unwrap();
        m.step_with(&mut PositionVerlet, &probe, DT).unwrap();
    }
    let moved = m.positions()[node as usize].x - m.rest_positions()[node as usize].x;
    assert!(moved > 0.001, "grasped node moved {moved}");
    assert!(probe.force().x < 0.0, "the device is pulled back");
    probe.release();
    assert!(probe.mesh_forces().all(|(_, f)| f == Vec3::ZERO));
    assert_eq!(probe.mode(), Mode::Contact);
}

#[test]
fn probe_multirate_fast_ticks_follow_the_tool_between_mesh_steps() {
    let mut m = sheet();
    let s = ProbeSettings {
        device_dt: DT / 4.0,
        ..settings(2000.0)
    };
    let mut probe: Probe<8> = m.new_probe(s).unwrap();
    let (_, surface) = target();
    let mut last = Vec3::ZERO;
    let mut changed = 0;
    for k in 0..4000 {
        let p = |sub: usize| {
            surface + Vec3::new(0.004 - 0.001 * ((4 * k + sub) as f32 / 16000.0), 0.0, 0.0)
        };
        last = probe
            .tick(
                &m.mesh(),
                m.state(),
                Tool {
                    position: p(0),
                    radius: 0.004,
                },
            )
            .unwrap();
        for sub in 1..4 {
            let f = probe
                .fast_tick(
                    &m.mesh(),
                    m.state(),
                    Tool {
                        position: p(sub),
                        radius: 0.004,
                    },
                )
                .unwrap();
            let on_mesh = probe.mesh_forces().fold(Vec3::ZERO, |a, (_, f)| a + f);
            let c = probe.coupling_force();
            assert!((on_mesh + c).length() <= 1e-5 * c.length().max(1e-3));
            if f != last {
                changed += 1;
            }
            last = f;
        }
        m.step_with(&mut PositionVerlet, &probe, DT).unwrap();
    }
    // Once in contact, the force moves at the device rate, not only at the mesh rate.
    assert!(changed > 1000, "{changed} fast ticks changed the force");
    assert!(last.x > 0.0);
}

/// A million ticks with the application changing its loads between them at random (setting,
/// adding, removing, clearing all): the probe never writes them, so they stay bit for bit what
/// the application last set; and on every tick the force the step applied to the mesh, read
/// back from the state's net forces, is minus the device force.
#[test]
fn probe_never_touches_the_users_loads_and_the_mesh_feels_minus_the_device_force() {
    use springmesh::mesh::MeshBuffer;
    use springmesh::{Integrator, Loads, State};
    use std::collections::BTreeMap;
    let mut buffer: Box<MeshBuffer<{ SHEET.node_count() }, { SHEET.spring_count() }>> =
        Box::default();
    SHEET.build(&mut buffer).unwrap();
    SHEET.pin_left_edge(&mut buffer).unwrap();
    let mesh = buffer.mesh();
    let mut state: Box<State<{ SHEET.node_count() }>> = Box::default();
    state.reset(&mesh).unwrap();
    let mut loads: Loads<8> = Loads::new();
    let mut probe: Probe<8> = Probe::new();
    probe
        .configure(settings(2000.0), &mesh, &mut state)
        .unwrap();
    let mut mirror: BTreeMap<u16, Vec3> = BTreeMap::new();
    let mut rnd = xorshift(0x2545_f491);
    let (_, surface) = target();
    let n = SHEET.node_count() as u32;
    let (mut coupled_ticks, mut worst) = (0u32, 0.0f32);
    for k in 0..1_000_000u32 {
        match rnd() % 16 {
            0 => {
                loads.clear_forces();
                mirror.clear();
            }
            1..=3 => {
                let i = (rnd() % n) as u16;
                let f = Vec3::new(0.0, (rnd() % 200) as f32 * 1e-4 - 0.01, 0.0);
                if loads.set_force(i, f).is_ok() {
                    mirror.insert(i, f);
                }
            }
            4 => {
                let i = (rnd() % n) as u16;
                loads.remove_force(i);
                mirror.remove(&i);
            }
            _ => {}
        }
        // The tool sweeps in and out of the free edge.
        let t = k as f32 * DT;
        let tool = Tool {
            position: surface
                + Vec3::new(
                    0.002 - 0.006 * (t * 5.0).sin().abs(),
                    0.004 * (t * 3.0).sin(),
                    0.0,
                ),
            radius: 0.005,
        };
        probe.tick(&mesh, &state, tool).unwrap();
        // The mesh feels the coupling, the device that and the port's damper to the ground.
        let device = probe.coupling_force();
        PositionVerlet
            .step(&mesh, &(&loads, &probe), &mut state, DT)
            .unwrap();
        // Springs cancel in the sum of net forces (pins included), leaving the loads.
        let net = state.forces().iter().fold(Vec3::ZERO, |a, f| a + *f);
        let user = loads.points().iter().fold(Vec3::ZERO, |a, p| a + p.force);
        let felt = net - user;
        let miss = (felt + device).length();
        worst = worst.max(miss);
        assert!(
            miss <= 1e-4,
            "tick {k}: mesh felt {felt:?}, device {device:?}"
        );
        coupled_ticks += (probe.coupled().count() > 0) as u32;
    }
    let held: BTreeMap<u16, Vec3> = loads.points().iter().map(|p| (p.node, p.force)).collect();
    assert_eq!(held.len(), mirror.len());
    for (i, f) in &mirror {
        let h = held[i];
        assert_eq!(
            [h.x.to_bits(), h.y.to_bits(), h.z.to_bits()],
            [f.x.to_bits(), f.y.to_bits(), f.z.to_bits()],
            "node {i}"
        );
    }
    assert!(
        coupled_ticks > 100_000,
        "the tool touched on {coupled_ticks} ticks"
    );
    println!(
        "probe: {coupled_ticks} coupled ticks of 10^6, {} loads held, largest |felt + device| {worst:.2e} N",
        mirror.len()
    );
}

/// Extreme but finite tools (radii up to 1e38, positions up to 3e38 m, jumps between them):
/// every force handed out with `Ok` is finite and within the limit, every force on the mesh is
/// finite, and a good tick after a refused one works.
#[test]
fn probe_extreme_tools_never_give_a_bad_force() {
    let mut m = sheet();
    let s = settings(2000.0);
    let mut probe: Probe<8> = m.new_probe(s).unwrap();
    let (_, surface) = target();
    let mut rnd = xorshift(0x9e37_79b9);
    let extreme = [0.0, 1e-30, 1e-3, 0.01, 1.0, 1e10, 1e19, 1e30, 1e37, 3e38];
    let (mut refused, mut ok) = (0u32, 0u32);
    for k in 0..100_000u32 {
        let pick = |r: u32| extreme[(r % extreme.len() as u32) as usize];
        let sign = |r: u32| if r & 1 == 0 { 1.0 } else { -1.0 };
        let offset = Vec3::new(
            sign(rnd()) * pick(rnd()),
            sign(rnd()) * pick(rnd()),
            sign(rnd()) * pick(rnd()),
        );
        let tool = Tool {
            position: surface + offset * if rnd().is_multiple_of(4) { 1.0 } else { 1e-3 },
            radius: pick(rnd()).max(1e-4),
        };
        let out = if k % 3 == 0 {
            probe.fast_tick(&m.mesh(), m.state(), tool)
        } else {
            probe.tick(&m.mesh(), m.state(), tool)
        };
        match out {
            Ok(f) => {
                ok += 1;
                assert!(
                    f.is_finite() && f.length() <= s.max_force,
                    "tick {k}: {f:?}"
                );
            }
            Err(_) => {
                refused += 1;
                assert_eq!(probe.force(), Vec3::ZERO);
            }
        }
        assert!(probe.mesh_forces().all(|(_, f)| f.is_finite()), "tick {k}");
        // The mesh itself is rebuilt when a huge force has thrown it away.
        if m.step_with(&mut PositionVerlet, &probe, DT).is_err() || m.max_displacement() > 1.0 {
            m.reset();
        }
        // After any tick, a good one works.
        if k % 97 == 0 {
            let good = Tool {
                position: surface + Vec3::new(0.004, 0.0, 0.0),
                radius: 0.005,
            };
            let f = probe.tick(&m.mesh(), m.state(), good).unwrap();
            assert!(f.is_finite());
        }
    }
    println!("probe extreme tools: {ok} ticks handed out a force, {refused} were refused");
    assert!(ok > 10_000 && refused > 100, "{ok} ok, {refused} refused");
}

/// The default settings configure on a 5 mm liver lattice (whose stiffest stable coupling at
/// 1 ms is 18 N/m), are refused
/// where the mesh itself is not stable at 1 ms, and the constructors say what the fields say.
#[test]
fn probe_default_settings_are_usable() {
    let (mut block, _) = springmesh_host_tests::pinned_block(&springmesh::Material::LIVER, 0.005);
    assert!(block.new_probe::<4>(ProbeSettings::default()).is_ok());
    let mut m = sheet();
    let refused = m.new_probe::<4>(ProbeSettings::default()).err();
    assert!(
        matches!(refused, Some(Error::StepTooLong { longest }) if longest < 1.0e-3),
        "{refused:?}"
    );
    let s = ProbeSettings::new(200.0, 0.1, 2.0, 0.05, 1.0e-4);
    assert_eq!((s.stiffness, s.dt, s.device_dt), (200.0, 1.0e-4, 1.0e-4));
    assert_eq!(Tool::new(Vec3::ZERO, 0.01).radius, 0.01);
}
