//! The device port tried as a device maker would (issue 33): a closed loop through a simulated
//! device and hand (`springmesh_host_tests::device`) on the coarse lobe at the haptic loop's
//! settings, over the masses a port can be told (unknown, true, three times and a third of the
//! true one), delays of 0 to 2 ticks, encoders of 0 to 20 um, devices at 1 and 4 kHz, and
//! presses, holds, wanders and let-gos at couplings up to the largest `configure` accepts.

use springmesh::port::{Controller, PortSettings};
use springmesh::{stability, Vec3};
use springmesh_host_tests::device::{Axes, Device, Hand, Rig, Script, Trace};
use springmesh_host_tests::surface::Lobe;

/// The largest coupling (N/m) the haptic loop's settings accept on `lobe`.
fn largest(lobe: &Lobe) -> f32 {
    let mut scratch = lobe.at_rest();
    stability::COUPLING_SHARE
        * stability::max_coupling_stiffness(
            &lobe.mesh,
            &mut scratch,
            lobe.dt,
            lobe.settings.damping,
        )
}

/// What one run showed.
#[derive(Debug, Default, Clone, Copy)]
struct Seen {
    /// Peak-to-peak (N) of the device force over the hold's last half, along the axis that
    /// swings most.
    swing: f64,
    /// The largest coupling force (N) over the same ticks.
    coupling: f64,
    /// The lowest port energy (J), observed and measured on the device's true motion.
    observed: f64,
    measured: f64,
    /// The largest force (N) the device got.
    force: f64,
    /// The largest brake (N) on a device moving into the tissue, and that tick's coupling.
    brake_in: f64,
    coupling_in: f64,
}

/// The ticks of `trace` from `from` on.
fn seen(trace: &Trace, from: usize) -> Seen {
    let n = trace.force.len();
    let tail = &trace.force[from.min(n)..];
    let swing = (0..3)
        .map(|a| {
            let c = |f: &Vec3| [f.x, f.y, f.z][a] as f64;
            let hi = tail.iter().map(c).fold(f64::NEG_INFINITY, f64::max);
            let lo = tail.iter().map(c).fold(f64::INFINITY, f64::min);
            hi - lo
        })
        .fold(0.0, f64::max);
    let coupling = trace.coupling[from.min(n)..]
        .iter()
        .map(|f| f.length() as f64)
        .fold(0.0, f64::max);
    let mut s = Seen {
        swing,
        coupling,
        observed: trace.observed.iter().map(|&e| e as f64).fold(0.0, f64::min),
        measured: trace.energy.iter().cloned().fold(0.0, f64::min),
        force: trace
            .force
            .iter()
            .map(|f| f.length() as f64)
            .fold(0.0, f64::max),
        ..Seen::default()
    };
    for k in 1..n {
        let v = sub(trace.position[k], trace.position[k - 1]);
        let c = trace.coupling[k];
        let inward = v[0] * c.x as f64 + v[1] * c.y as f64 + v[2] * c.z as f64 <= 0.0;
        let brake = (trace.force[k] - c).length() as f64;
        if inward && brake > s.brake_in {
            (s.brake_in, s.coupling_in) = (brake, c.length() as f64);
        }
    }
    s
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// The mean kinetic energy (J) over ticks `range`.
fn kinetic(trace: &Trace, range: std::ops::Range<usize>) -> f64 {
    let n = range.len() as f64;
    trace.kinetic[range].iter().sum::<f64>() / n
}

#[test]
fn safety_port_presses_holds_and_wanders_over_every_mass_delay_encoder_and_rate() {
    let lobe = Lobe::new();
    let largest = largest(&lobe);
    let hands = [
        Hand::LOOSE,
        Hand::FIRM,
        Hand {
            stiffness: 1000.0,
            damping: 6.0,
        },
    ];
    let (mut runs, mut worst_swing, mut worst_brake, mut worst_floor) = (0, 0.0f64, 0.0f64, 0.0f64);
    let mut failures = Vec::new();
    for rate in [1usize, 4] {
        for told in [0.0, 1.0, 3.0, 1.0 / 3.0] {
            for delay in 0..=2 {
                for resolution in [0.0, 5e-6, 2e-5] {
                    for (i, script) in [
                        Script::Press {
                            speed: 4e-3,
                            depth: 4e-3,
                        },
                        Script::Hold { depth: 3e-3 },
                        Script::Random {
                            seed: 7 + runs as u64,
                            hold: 1.5,
                        },
                    ]
                    .into_iter()
                    .enumerate()
                    {
                        let hand = hands[(runs + i) % hands.len()];
                        let device = Device {
                            mass: [0.03, 0.1, 0.3][(runs / 3) % 3],
                            resolution,
                            axes: if i == 2 { Axes::Three } else { Axes::One },
                            ..Device::LIGHT
                        };
                        let mut rig = Rig::new(&lobe, device, hand, delay);
                        rig.told = told;
                        rig.rate = rate;
                        rig.settings.stiffness = [0.5, 1.0][runs % 2] * largest;
                        let (ticks, hold) = match script {
                            Script::Press { .. } => (2500, 1500),
                            Script::Hold { .. } => (1500, 500),
                            _ => (2500, 1500),
                        };
                        let trace = rig.run(&lobe, script, ticks * rate);
                        let from = (hold + (ticks - hold) / 2) * rate;
                        let s = seen(&trace, from);
                        let floor = PortSettings {
                            resolution: resolution as f32,
                            ..PortSettings::DEFAULT
                        }
                        .floor(s.force as f32) as f64;
                        let what = format!(
                            "{rate} kHz, told {told:.2} of {} kg, delay {delay}, {:.0} um, {script:?}, {hand:?}, {:.1} N/m",
                            device.mass,
                            resolution * 1e6,
                            rig.settings.stiffness
                        );
                        if s.swing > 2.0 * s.coupling.max(1e-3) {
                            failures.push(format!(
                                "{what}: swing {:.4} N, coupling {:.4} N",
                                s.swing, s.coupling
                            ));
                        }
                        if s.brake_in > s.coupling_in + 1e-6 {
                            failures.push(format!(
                                "{what}: brake {:.4} N moving in, coupling {:.4} N",
                                s.brake_in, s.coupling_in
                            ));
                        }
                        if s.observed < floor || s.measured < floor {
                            failures.push(format!("{what}: energy {:.3e} J observed, {:.3e} J measured, floor {floor:.3e} J", s.observed, s.measured));
                        }
                        worst_swing = worst_swing.max(s.swing / s.coupling.max(1e-3));
                        worst_brake = worst_brake.max(s.brake_in / s.coupling_in.max(1e-9));
                        worst_floor = worst_floor.max(s.measured.min(s.observed) / floor);
                        assert!(s.force <= rig.settings.max_force as f64);
                        runs += 1;
                    }
                }
            }
        }
    }
    none_failed(
        format!("port safety: {runs} runs; hold swing at most {worst_swing:.2} of the coupling force; brake moving in at most {worst_brake:.2} of the coupling force; port energy at most {worst_floor:.2} of the floor"),
        &failures,
    );
}

/// Prints `summary` with the count of `failures` and the first 40 of them; fails on any.
fn none_failed(summary: String, failures: &[String]) {
    println!("{summary}; {} failures", failures.len());
    for f in failures.iter().take(40) {
        println!("  {f}");
    }
    assert!(failures.is_empty());
}

/// Ticks (at 1 kHz) of a let-go run: 1 s pressed, 8 s let go of.
const LET_GO: usize = 9000;

/// A light device pressed 4 mm in by `hand`, let go of at 1 s, resting on the tissue under
/// the device's residual weight: the mean kinetic energy (J) in the first and the last of
/// the eight seconds after, and the trace.
fn let_go(lobe: &Lobe, rig: &Rig) -> (f64, f64, Trace) {
    let rate = rig.rate;
    let trace = rig.run(lobe, Script::Release { at: 1.0 }, LET_GO * rate);
    let (first, last) = (
        kinetic(&trace, 1000 * rate..2000 * rate),
        kinetic(&trace, (LET_GO - 1000) * rate..LET_GO * rate),
    );
    (first, last, trace)
}

#[test]
fn safety_port_a_device_let_go_of_comes_to_rest() {
    let lobe = Lobe::new();
    let largest = largest(&lobe);
    let (mut runs, mut worst) = (0, 0.0f64);
    let mut failures = Vec::new();
    for rate in [1usize, 4] {
        for told in [0.0, 1.0, 3.0, 1.0 / 3.0] {
            for delay in 0..=2 {
                for (resolution, mass) in [(0.0, 0.05), (5e-6, 0.03), (2e-5, 0.3)] {
                    let device = Device {
                        mass,
                        resolution,
                        weight: springmesh_host_tests::device::WEIGHT,
                        ..Device::LIGHT
                    };
                    let hand = [Hand::LOOSE, Hand::FIRM, Hand::TIGHT][runs % 3];
                    let mut rig = Rig::new(&lobe, device, hand, delay);
                    rig.told = told;
                    rig.rate = rate;
                    rig.settings.stiffness = [1.0, 0.5][runs % 2] * largest;
                    let (first, last, trace) = let_go(&lobe, &rig);
                    let s = seen(&trace, (LET_GO - 1000) * rate);
                    let what = format!(
                        "{rate} kHz, told {told:.2} of {mass} kg, delay {delay}, {:.0} um, {hand:?}, {:.1} N/m",
                        resolution * 1e6,
                        rig.settings.stiffness
                    );
                    if last >= 0.01 * first {
                        failures.push(format!("{what}: kinetic {first:.3e} -> {last:.3e} J"));
                    }
                    if s.swing > 2.0 * s.coupling.max(1e-3) {
                        failures.push(format!(
                            "{what}: swing {:.4} N, coupling {:.4} N",
                            s.swing, s.coupling
                        ));
                    }
                    worst = worst.max(last / first);
                    runs += 1;
                }
            }
        }
    }
    none_failed(
        format!("let go: {runs} runs; the last second's kinetic energy at most {worst:.2e} of the first's"),
        &failures,
    );
}

/// A grip with no damping of its own does not grow with the controller on.
#[test]
fn safety_port_an_undamped_grip_does_not_grow() {
    let lobe = Lobe::new();
    let largest = largest(&lobe);
    let mut worst = 0.0f64;
    for rate in [1usize, 4] {
        for delay in 0..=2 {
            for stiffness in [200.0, 1000.0] {
                let hand = Hand {
                    stiffness,
                    damping: 0.0,
                };
                let mut rig = Rig::new(&lobe, Device::LIGHT, hand, delay);
                rig.told = 0.0;
                rig.rate = rate;
                rig.settings.stiffness = largest;
                let trace = rig.run(&lobe, Script::Hold { depth: 3e-3 }, 4000 * rate);
                let (first, last) = (
                    kinetic(&trace, 1000 * rate..2000 * rate),
                    kinetic(&trace, 3000 * rate..4000 * rate),
                );
                println!("undamped grip {stiffness} N/m, delay {delay}, {rate} kHz: kinetic {first:.3e} -> {last:.3e} J");
                assert!(last <= first, "{first:e} -> {last:e}");
                worst = worst.max(last / first);
            }
        }
    }
    println!("undamped grip: the last second's kinetic energy at most {worst:.2} of the second's");
}

/// The stiffness (N/m) a device let go of rests on: the coupling of `stiffness` (N/m) in
/// series with the tissue, force over depth in the last second of a let-go run with a
/// device damped well past the edge.
fn felt(lobe: &Lobe, stiffness: f32) -> f32 {
    let device = Device {
        friction: 0.5,
        resolution: 0.0,
        weight: springmesh_host_tests::device::WEIGHT,
        ..Device::LIGHT
    };
    let mut rig = Rig::new(lobe, device, Hand::LOOSE, 0);
    rig.port.controller = Controller::Off;
    rig.settings.stiffness = stiffness;
    let (_, _, trace) = let_go(lobe, &rig);
    let last = trace.force.len() - 1000..trace.force.len();
    let force: f64 = trace.coupling[last.clone()]
        .iter()
        .map(|f| f.z as f64)
        .sum();
    let depth: f64 = trace.position[last]
        .iter()
        .map(|p| trace.touch - p[2])
        .sum();
    (force / depth) as f32
}

/// `Colgate::margin` tells a device let go of on the coupling, without the controller, that
/// comes to rest from one that buzzes, over couplings up to the largest accepted, device
/// damping, masses, delays and rates. Taken at the stiffness the device feels, every run
/// whose margin is over [`EDGE`] of the spring's share is stable, every one under it
/// unstable; taken at the coupling's own, as `Probe::colgate` reports it, no buzzing device
/// is called stable.
/// How near the edge (in the spring's share of the margin) a run may go either way.
const EDGE: f32 = 0.15;

#[test]
fn safety_colgate_margin_separates_stable_from_unstable_devices() {
    let lobe = Lobe::new();
    let largest = largest(&lobe);
    let felts = [1.0, 0.5, 0.25].map(|f| felt(&lobe, f * largest));
    let (mut stable, mut unstable, mut edge) = (0, 0, 0);
    let mut wrong = Vec::new();
    for rate in [1usize, 4] {
        for delay in 0..=2u8 {
            for friction in [0.001, 0.01, 0.03, 0.06, 0.12, 0.2] {
                for (fraction_index, (fraction, mass)) in [(1.0, 0.05), (0.5, 0.3), (0.25, 0.03)]
                    .into_iter()
                    .enumerate()
                {
                    let device = Device {
                        mass,
                        friction,
                        resolution: 0.0,
                        weight: springmesh_host_tests::device::WEIGHT,
                        ..Device::LIGHT
                    };
                    let mut rig = Rig::new(&lobe, device, Hand::LOOSE, delay as usize);
                    rig.port.controller = Controller::Off;
                    rig.rate = rate;
                    rig.settings.stiffness = fraction * largest;
                    let s = rig.settings;
                    let conservative = springmesh::port::Colgate::of(
                        s.stiffness,
                        s.damping,
                        s.dt / rate as f32,
                        delay,
                        friction as f32,
                    );
                    let (first, last, _) = let_go(&lobe, &rig);
                    let felt = felts[fraction_index];
                    let c = springmesh::port::Colgate::of(
                        felt,
                        s.damping,
                        s.dt / rate as f32,
                        delay,
                        friction as f32,
                    );
                    let spring = c.required - s.damping;
                    let grows = last > first;
                    let what = format!(
                        "{rate} kHz, delay {delay}, b {friction}, {mass} kg, {:.1} N/m felt {felt:.1} N/m: margin {:.4} N s/m ({:.2} of the spring's {spring:.4}), conservative {:.4}, kinetic {first:.2e} -> {last:.2e} J",
                        s.stiffness, c.margin, c.margin / spring, conservative.margin
                    );
                    // The coupling's own stiffness gives a margin that never calls a
                    // buzzing device stable.
                    if conservative.stable() && grows {
                        wrong.push(format!("conservative: {what}"));
                    }
                    println!("{what}");
                    if c.margin.abs() < EDGE * spring {
                        edge += 1;
                    } else if c.stable() {
                        stable += 1;
                        if grows {
                            wrong.push(what);
                        }
                    } else {
                        unstable += 1;
                        if !grows {
                            wrong.push(what);
                        }
                    }
                }
            }
        }
    }
    println!(
        "colgate margin: {stable} stable and {unstable} unstable as it says, {edge} within {EDGE} of the edge, {} wrong",
        wrong.len()
    );
    for w in &wrong {
        println!("  wrong: {w}");
    }
    assert!(wrong.is_empty() && stable > 10 && unstable > 10);
}

/// Every refusal names its limit (issue 33, item 11): a step the mesh cannot take, a coupling
/// over the ceiling, a probe smaller than the widest patch; and the ceiling is the mesh's,
/// whichever state is lent.
#[test]
fn safety_refusals_name_their_limits() {
    use springmesh::Error;
    let lobe = Lobe::new();
    let settled = lobe.settled.clone();
    // The ceiling at rest and settled: the same.
    let (mut rest, mut moved) = (lobe.at_rest(), settled.clone());
    let s = lobe.settings;
    let at_rest = stability::max_coupling_stiffness(&lobe.mesh, &mut rest, s.dt, s.damping);
    let at_settled = stability::max_coupling_stiffness(&lobe.mesh, &mut moved, s.dt, s.damping);
    println!(
        "refusals: coupling ceiling {at_rest} N/m at rest, {at_settled} N/m lent a settled state"
    );
    assert_eq!(at_rest, at_settled);
    // Too stiff: the refusal names the ceiling, which is accepted.
    let mut probe: Box<springmesh::Probe<24>> = Box::default();
    let stiff = springmesh::ProbeSettings {
        stiffness: 3.0 * at_rest,
        ..s
    };
    let Err(Error::CouplingTooStiff { ceiling }) = probe.configure(stiff, &lobe.mesh, &mut rest)
    else {
        panic!("not refused by its ceiling");
    };
    println!(
        "refusals: {} N/m refused, ceiling {ceiling} N/m",
        stiff.stiffness
    );
    assert_eq!(ceiling, stability::COUPLING_SHARE * at_rest);
    let at = springmesh::ProbeSettings {
        stiffness: ceiling,
        ..s
    };
    assert!(probe.configure(at, &lobe.mesh, &mut rest).is_ok());
    // A step too long for any coupling: the refusal names the longest step that takes this
    // one, at which it is accepted.
    let long = springmesh::ProbeSettings {
        dt: 4.0e-3,
        device_dt: 4.0e-3,
        ..s
    };
    let Err(Error::StepTooLong { longest }) = probe.configure(long, &lobe.mesh, &mut rest) else {
        panic!("not refused by its step");
    };
    println!(
        "refusals: a {} s step refused, longest {longest} s",
        long.dt
    );
    assert!(longest > 0.0 && longest < long.dt);
    for (fraction, accepted) in [(0.999, true), (1.01, false)] {
        let dt = fraction * longest;
        let t = springmesh::ProbeSettings {
            dt,
            device_dt: dt,
            ..s
        };
        assert_eq!(
            probe.configure(t, &lobe.mesh, &mut rest).is_ok(),
            accepted,
            "{dt} s"
        );
    }
    // A probe smaller than the widest patch: the refusal names the slots it needs, and a
    // probe of that many is taken.
    let boundary = lobe.boundary();
    let needed = boundary.widest_patch();
    let mut small: Box<springmesh::Probe<12>> = Box::default();
    small.configure(s, &lobe.mesh, &mut rest).unwrap();
    let tool = springmesh::Tool::new(Vec3::new(0.0, 0.0, 0.03), 0.004);
    assert_eq!(
        small.surface_tick(&lobe.mesh, &boundary, &settled, tool),
        Err(Error::ProbeTooSmall {
            needed: needed as u16
        })
    );
    let mut fits: Box<springmesh::Probe<18>> = Box::default();
    assert_eq!(needed, 18);
    fits.configure(s, &lobe.mesh, &mut rest).unwrap();
    assert!(fits
        .surface_tick(&lobe.mesh, &boundary, &settled, tool)
        .is_ok());
    // Their words name the limit and its unit.
    let words = Error::CouplingTooStiff { ceiling: 60.5 }.to_string();
    assert!(words.contains("60.5 N/m"), "{words}");
    let words = Error::StepTooLong { longest: 0.00025 }.to_string();
    assert!(words.contains("0.00025 s"), "{words}");
    let words = Error::ProbeTooSmall { needed: 18 }.to_string();
    assert!(words.contains("18 slots"), "{words}");
}

/// A reach whose patch `G` cannot hold is reported each tick (issue 33, item 9): under a
/// 5 mm reach the coarse lobe's patch is wider than a `Probe<24>`.
#[test]
fn safety_a_reach_cut_at_g_is_reported() {
    use springmesh::contact::ProxySettings;
    use springmesh_host_tests::surface::{N, RADIUS};
    let reach = ProxySettings {
        reach: 0.005,
        ..ProxySettings::DEFAULT
    };
    let mut wide: Lobe<N, 1024> = Lobe::of(Lobe::new().mesh, springmesh_host_tests::haptic::DT);
    wide.proxy = reach;
    let mut narrow = Lobe::new();
    narrow.proxy = reach;
    let boundary = narrow.boundary();
    let (top, _) = narrow
        .height(narrow.settled.positions(), (0.0, 0.0))
        .unwrap();
    let pressed = springmesh::Tool::new(
        Vec3::new(0.0, 0.0, (top + RADIUS as f64 - 2e-3) as f32),
        RADIUS,
    );
    let mut all = wide.probe();
    let mut cut = narrow.probe();
    let mut counts = Vec::new();
    for k in 0..20 {
        all.surface_tick(&wide.mesh, &boundary, &wide.settled, pressed)
            .unwrap();
        cut.surface_tick(&narrow.mesh, &boundary, &narrow.settled, pressed)
            .unwrap();
        assert!(!all.saturated(), "tick {k}");
        assert!(cut.saturated(), "tick {k}: not reported");
        counts.push((all.coupled().count(), cut.coupled().count()));
    }
    println!(
        "reach 5 mm: the patch takes {} nodes, a Probe<24> {} and says so each tick",
        counts[0].0, counts[0].1
    );
    assert!(counts.iter().all(|&(a, c)| a > 24 && c == 24));
}

/// Points of a 3 mm grid within 12.4 mm of the top's axis (57 points), and of a 6 mm grid
/// (13 points) for the slower presses.
fn grid(step: f64) -> Vec<(f64, f64)> {
    let n = (12.4e-3 / step) as i32;
    let mut out = Vec::new();
    for i in -n..=n {
        for j in -n..=n {
            let (x, y) = (i as f64 * step, j as f64 * step);
            if x * x + y * y <= 12.4e-3 * 12.4e-3 {
                out.push((x, y));
            }
        }
    }
    out
}

/// What a press showed after first contact: the ticks with no force while the mesh is whole,
/// the deepest press (m, below the settled surface) of one, the ticks with no force where
/// the mesh under the tool has inverted, and the largest change of force (N) a tick.
#[derive(Debug, Default, Clone, Copy)]
struct Held {
    zero: usize,
    lost_at: f64,
    inverted: usize,
    jump: f64,
    /// How far in (m) the force first changed by over 10 mN in a tick, or infinity.
    rough_from: f64,
}

fn held(samples: &[springmesh_host_tests::surface::Sample], top: f64) -> Held {
    let first = samples.iter().position(|s| s.force != Vec3::ZERO);
    let mut h = Held {
        rough_from: f64::INFINITY,
        ..Held::default()
    };
    let Some(first) = first else {
        h.zero = usize::MAX;
        return h;
    };
    for w in samples[first..].windows(2) {
        let change = (w[1].force - w[0].force).length() as f64;
        h.jump = h.jump.max(change);
        if change > 0.010 {
            h.rough_from = h.rough_from.min(top - w[1].bottom);
        }
        if w[1].inverted {
            h.inverted += 1;
        } else if w[1].force == Vec3::ZERO {
            h.zero += 1;
            h.lost_at = h.lost_at.max(top - w[1].bottom);
        }
    }
    h
}

/// Straight-down presses to 15 mm with 2, 4 and 6 mm tools: no tick after first contact is
/// without force while the mesh is whole (issue 33, item 7). Deep under the 2 mm tool the
/// tissue folds and closes over it; the proxy then holds the tool as embedded (its winding
/// number), where the walk alone let go in one press of 57 on the coarse lobe and three of 13
/// on the 840-node one. Where a tetrahedron has turned inside out under the tool there is no
/// surface to keep; those ticks are counted apart.
fn presses_keep_the_surface<const M: usize, const G: usize>(
    name: &str,
    lobe: &Lobe<M, G>,
    points: &[(f64, f64)],
    speed: f64,
) -> (Vec<(f32, Held)>, f64) {
    let mut out = Vec::new();
    let (mut worst_jump, mut broken) = (0.0f64, 0);
    for radius in [0.002f32, 0.004, 0.006] {
        for &at in points {
            let Some((top, _)) = lobe.height(lobe.settled.positions(), at) else {
                continue;
            };
            let s = springmesh_host_tests::surface::press_with(
                lobe,
                at,
                top + 1e-3,
                top - 15e-3,
                speed,
                radius,
            );
            let h = held(&s, top);
            worst_jump = worst_jump.max(h.jump);
            broken += (h.inverted > 0) as usize;
            if h.zero > 0 {
                println!("  {name}, {} mm tool at ({:.1}, {:.1}) mm: {} zero-force ticks, the deepest {:.2} mm in", radius * 1e3, at.0 * 1e3, at.1 * 1e3, h.zero, h.lost_at * 1e3);
            }
            out.push((radius, h));
        }
    }
    for radius in [0.002f32, 0.004, 0.006] {
        let of = out.iter().filter(|(r, _)| *r == radius);
        println!(
            "{name}, {} mm tool: {} presses to 15 mm at {} mm/s, {} with zero-force ticks while the mesh is whole; largest change of force a tick {:.1} mN, none over 10 mN down to {:.2} mm in",
            radius * 1e3,
            of.clone().count(),
            speed * 1e3,
            of.clone().filter(|(_, h)| h.zero > 0).count(),
            of.clone().map(|(_, h)| h.jump).fold(0.0, f64::max) * 1e3,
            of.clone().map(|(_, h)| h.rough_from).fold(f64::INFINITY, f64::min) * 1e3
        );
    }
    println!("{name}: {broken} presses lost the force where a tetrahedron had turned inside out under the tool; largest change of force a tick {worst_jump:.4} N");
    (out, worst_jump)
}

/// Presses with a zero-force tick while the mesh is whole.
fn lost(presses: &[(f32, Held)]) -> usize {
    presses.iter().filter(|(_, h)| h.zero > 0).count()
}

#[test]
fn safety_proxy_deep_presses_keep_the_surface_on_the_coarse_lobe() {
    let lobe = Lobe::new();
    let (presses, _) = presses_keep_the_surface("coarse lobe", &lobe, &grid(3e-3), 0.02);
    assert_eq!(lost(&presses), 0);
}

/// The 840-node lobe at half its safe step, at rest, under its own patch: 5 mm/s presses to 15 mm
/// keep the surface while the mesh is whole, and are smooth to 4 mm in (issue 33, item 8).
#[test]
fn safety_proxy_presses_on_the_fine_lobe_keep_the_surface_and_do_not_chatter() {
    use springmesh_host_tests::golden::lobe;
    let mesh = lobe::MESH.mesh().unwrap();
    let mut scratch: Box<springmesh::State<{ lobe::NODES }>> = Box::default();
    scratch.reset(&mesh).unwrap();
    let safe = springmesh::Integrator::safe_step(&springmesh::PositionVerlet, &mesh, &mut scratch)
        .unwrap();
    let mut fine: Lobe<{ lobe::NODES }> = Lobe::of(mesh, (0.5 * safe * 1e6).floor() * 1e-6);
    // Under its own weight the 840-node lobe hangs from its pins, 73 mm at its tip (a 3.5 kPa
    // cantilever of its size sags some 56 mm by beam theory), its top turned into a wall: it is
    // pressed at rest without gravity, the shape of an organ that lies on something.
    fine.loads.set_gravity(Vec3::ZERO).unwrap();
    fine.settled.reset(&fine.mesh).unwrap();
    let hanging = {
        let mut hung: Lobe<{ lobe::NODES }> = Lobe::of(mesh, fine.dt);
        hung.come_to_rest(2.0);
        hung.settled.max_displacement(&hung.mesh)
    };
    let coarse = Lobe::new();
    let sags = coarse.settled.max_displacement(&coarse.mesh);
    println!(
        "840-node lobe: hangs {:.1} mm at its tip under gravity, at rest; the coarse lobe settled {:.1} mm",
        hanging * 1e3,
        sags * 1e3
    );
    assert!(hanging > 0.05);
    let (presses, _) = presses_keep_the_surface("840-node lobe", &fine, &grid(6e-3), 0.005);
    assert_eq!(lost(&presses), 0);
    // Smooth, no tick's force changing by over 10 mN, to 4 mm in with every tool; past that the
    // springs-only surface folds under the tool, and the force swings up to the slew.
    assert!(presses.iter().all(|(_, h)| h.rough_from >= 0.004));
}

/// A press into the coarse lobe's side: the tool from `y` = 30 mm (or -30) at `(x, z)`
/// moving toward the axis at 20 mm/s, 5 mm past its first force; the samples after it.
fn side_press(lobe: &Lobe, x: f32, z: f32, side: f32, radius: f32) -> (Vec<Vec3>, f32) {
    use springmesh::{Integrator, PositionVerlet, Tool};
    let mut state = lobe.settled.clone();
    let mut probe = lobe.probe();
    let boundary = lobe.boundary();
    let step = 0.02 * lobe.dt;
    let mut out = Vec::new();
    let mut first = None;
    let mut lean = 0.0f32;
    for k in 0..3000 {
        let y = side * (0.03 - k as f32 * step);
        let tool = Tool::new(Vec3::new(x, y, z), radius);
        let f = probe
            .surface_tick(&lobe.mesh, &boundary, &state, tool)
            .unwrap();
        if let Some(c) = probe.contact() {
            let [a, b, d] = c.corners.map(|i| state.positions()[i as usize]);
            let face = (b - a).cross(d - a);
            let cos = c.normal.dot(face) / face.length();
            lean = lean.max(cos.clamp(-1.0, 1.0).acos().to_degrees());
        }
        PositionVerlet
            .step(&lobe.mesh, &(&lobe.loads, &*probe), &mut state, lobe.dt)
            .unwrap();
        if first.is_none() && f != Vec3::ZERO {
            first = Some(k);
        }
        match first {
            Some(f0) if k > f0 + (0.005 / step) as usize => break,
            Some(_) => out.push(f),
            None => {}
        }
    }
    (out, lean)
}

/// Side presses keep the surface (issue 33, item 10): no zero-force tick after first
/// contact; the force's lean off the face it presses is printed.
#[test]
fn safety_proxy_side_presses_keep_the_surface() {
    let lobe = Lobe::new();
    let (mut presses, mut failures, mut lean) = (0, Vec::new(), 0.0f32);
    for x in [-0.012f32, -0.006, 0.0, 0.006, 0.012, 0.018] {
        for (side, z) in [
            (1.0f32, 0.004f32),
            (-1.0, 0.004),
            (1.0, 0.01),
            (-1.0, 0.01),
            (1.0, 0.013),
            (-1.0, 0.013),
        ] {
            for radius in [0.002f32, 0.004] {
                let (s, leant) = side_press(&lobe, x, z, side, radius);
                lean = lean.max(leant);
                if s.is_empty() {
                    continue;
                }
                presses += 1;
                let zero = s.iter().filter(|f| **f == Vec3::ZERO).count();
                if zero > 0 {
                    failures.push(format!("x {:.0} mm, z {:.0} mm, side {side}, {} mm tool: {zero} zero-force ticks of {}", x * 1e3, z * 1e3, radius * 1e3, s.len()));
                }
            }
        }
    }
    println!(
        "side presses: {presses}, {} with zero-force ticks; the force at most {lean:.1} degrees off the face it presses",
        failures.len()
    );
    for f in &failures {
        println!("  {f}");
    }
    assert!(presses >= 20 && failures.is_empty());
}
