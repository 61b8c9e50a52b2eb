//! The device port (`springmesh::port`) closed through a simulated device and hand
//! (`springmesh_host_tests::device`) on the coarse lobe with the haptic loop's settings: a
//! set-up that buzzes without the passivity controller, the same set-up with it, random hand
//! motion over every coupling, grip and delay, and the stiffness felt with and without it.

use springmesh::port::{Colgate, Controller, PortSettings};
use springmesh::{stability, Vec3};
use springmesh_host_tests::device::{lowest, Axes, Device, Hand, Rig, Script, Trace, LET_GO_TICKS};
use springmesh_host_tests::surface::Lobe;

#[test]
fn passivity_without_the_controller_a_device_let_go_of_buzzes() {
    let lobe = Lobe::new();
    let (rig, trace) = Rig::let_go(&lobe, Controller::Off);
    // Colgate's condition fails for the device alone: the buzz is expected.
    let colgate = Colgate::of(
        rig.settings.stiffness,
        rig.settings.damping,
        rig.settings.device_dt,
        2,
        rig.device.friction as f32,
    );
    assert!(!colgate.holds(), "{colgate:?}");
    let (observed, measured) = lowest(&trace);
    let after = 1000;
    let (first, last) = trace.decay(after);
    // The energy it gave out, by second since the hand let go.
    let by_second: Vec<f64> = (1..=5)
        .map(|s| {
            trace.energy[after..after + s * 1000]
                .iter()
                .cloned()
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    println!(
        "controller off: {colgate:?}; port energy at least {observed:.3e} J observed, {measured:.3e} J measured; lowest by second since let go {by_second:?} J; kinetic energy {first:.2e} J in the first 10% after, {last:.2e} J in the last 10%"
    );
    assert!(observed < -1e-4 && measured < -1e-4);
    // Grows: every second gives out more than the last, until the device breaks through
    // the surface in the fifth.
    assert!(
        by_second[..4].windows(2).all(|w| w[1] < w[0]),
        "{by_second:?}"
    );
    assert!(last > 10.0 * first, "{first:e} -> {last:e}");
}

#[test]
fn passivity_with_the_controller_the_same_device_stays_passive() {
    let lobe = Lobe::new();
    let (rig, trace) = Rig::let_go(&lobe, Controller::On);
    let (observed, measured) = lowest(&trace);
    let after = 1000;
    let (first, last) = trace.decay(after);
    let acted = trace.damping.iter().filter(|&&d| d > 0.0).count();
    let fmax = trace.force.iter().map(|f| f.length()).fold(0.0, f32::max);
    println!(
        "controller on: port energy at least {observed:.3e} J observed, {measured:.3e} J measured; kinetic energy {first:.2e} J in the first 10% after, {last:.2e} J in the last 10%; the damper acted at {acted} of {LET_GO_TICKS} ticks; |F| at most {fmax:.3} N"
    );
    assert!(observed >= -1e-6 && measured >= -1e-6);
    assert!(fmax <= rig.settings.max_force);
    // The buzz dies out: the device has almost no friction, and a port that only took back
    // what it gave would leave it ringing; the controller's stabiliser damps it.
    assert!(last < 0.01 * first, "{first:e} -> {last:e}");
    assert!(acted > 0);
}

/// 10^6 ticks: every coupling stiffness (a quarter, a half and all of the largest the
/// settings accept), grip (loose, firm, tight) and delay (0 to 2 ticks), on a light 1-DOF and
/// a heavy 3-DOF device, each run a random wander of the hand and then a hold.
///
/// The largest coupling the settings accept is `COUPLING_SHARE` of the mesh's stability
/// ceiling: at every coupling up to it the observed energy never falls below -1e-6 J.
///
/// No sustained oscillation: a hold's kinetic energy in its last 10% is below 1% of that in
/// its first 10%.
#[test]
fn passivity_random_hand_motion_over_every_coupling_grip_and_delay() {
    let lobe = Lobe::new();
    let mut scratch = lobe.at_rest();
    let largest = stability::COUPLING_SHARE
        * stability::max_coupling_stiffness(
            &lobe.mesh,
            &mut scratch,
            lobe.dt,
            lobe.settings.damping,
        );
    let devices = [
        Device::LIGHT,
        Device {
            axes: Axes::Three,
            ..Device::HEAVY
        },
    ];
    let (mut ticks, mut runs, mut seed) = (0usize, 0usize, 1u64);
    let (mut worst_observed, mut worst_measured, mut worst_ratio) =
        (f64::INFINITY, f64::INFINITY, 0.0f64);
    let per_run = 1_000_000 / 54 + 1;
    let hold = 0.3 * per_run as f64 * lobe.dt as f64;
    for fraction in [0.25f32, 0.5, 1.0] {
        for hand in [Hand::LOOSE, Hand::FIRM, Hand::TIGHT] {
            for delay in 0..=2 {
                for device in devices {
                    let mut rig = Rig::new(&lobe, device, hand, delay);
                    rig.settings.stiffness = fraction * largest;
                    seed += 1;
                    let trace = rig.run(&lobe, Script::Random { seed, hold }, per_run);
                    let (observed, measured) = lowest(&trace);
                    let held = trace.hold.expect("a hold");
                    let (first, last) = trace.decay(held);
                    let fmax = trace.force.iter().map(|f| f.length()).fold(0.0, f32::max);
                    let what = format!(
                        "k {:.1} N/m, {hand:?}, delay {delay}, {:?}",
                        rig.settings.stiffness, device.axes
                    );
                    assert!(observed >= -1e-6, "{what}: observed {observed:e} J");
                    assert!(fmax <= rig.settings.max_force, "{what}: |F| {fmax}");
                    assert!(last < 0.01 * first, "{what}: hold {first:e} -> {last:e} J");
                    worst_observed = worst_observed.min(observed);
                    worst_measured = worst_measured.min(measured);
                    worst_ratio = worst_ratio.max(last / first);
                    ticks += per_run;
                    runs += 1;
                }
            }
        }
    }
    println!(
        "random hand motion: {runs} runs, {ticks} ticks, largest coupling {largest:.1} N/m; port energy at least {worst_observed:.3e} J observed, {worst_measured:.3e} J measured; a hold's last 10% at most {:.2e} of its first 10% in kinetic energy",
        worst_ratio
    );
    assert!(ticks >= 1_000_000);
    assert!(worst_measured >= -1e-4, "measured {worst_measured:e} J");
}

/// The stiffness (N/m) felt over a slow press: the slope of the device force against the
/// device's depth from 1 mm to 3 mm into the settled surface.
fn felt(trace: &Trace, top: f64) -> f64 {
    let points: Vec<(f64, f64)> = trace
        .position
        .iter()
        .zip(&trace.force)
        .map(|(p, f): (&[f64; 3], &Vec3)| (top - p[2], f.z as f64))
        .filter(|(d, _)| (1e-3..=3e-3).contains(d))
        .collect();
    let n = points.len() as f64;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / n, sy / n);
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    sxy / sxx
}

#[test]
fn passivity_the_controller_leaves_a_stable_press_as_it_was() {
    let lobe = Lobe::new();
    let (surface, _) = lobe.height(lobe.settled.positions(), (0.0, 0.0)).unwrap();
    let top = surface + springmesh_host_tests::surface::RADIUS as f64;
    for (device, hand) in [(Device::HEAVY, Hand::TIGHT), (Device::LIGHT, Hand::FIRM)] {
        let mut k = [0.0; 2];
        for (i, controller) in [Controller::Off, Controller::On].into_iter().enumerate() {
            let mut rig = Rig::new(&lobe, device, hand, 1);
            rig.port.controller = controller;
            let trace = rig.run(&lobe, Script::Hold { depth: 4e-3 }, 600);
            k[i] = felt(&trace, top);
        }
        println!(
            "slow press, {hand:?}: felt {:.2} N/m without the controller, {:.2} N/m with it",
            k[0], k[1]
        );
        assert!(k[0] > 10.0, "{k:?}");
        assert!((k[1] / k[0] - 1.0).abs() < 0.05, "{k:?}");
    }
}

#[test]
fn passivity_colgate_is_reported_for_the_settings() {
    let lobe = Lobe::new();
    let mut probe = lobe.probe();
    let port = PortSettings {
        delay: 2,
        device_damping: 0.05,
        ..PortSettings::DEFAULT
    };
    probe.set_port(port).unwrap();
    let s = lobe.settings;
    let c = probe.colgate();
    let required = s.stiffness * s.device_dt * 2.5 + s.damping;
    println!("Colgate at {} N/m, 2 ticks late: {c:?}", s.stiffness);
    assert!((c.required - required).abs() <= 1e-6 * required);
    assert_eq!(c.device, 0.05);
    assert_eq!(c.holds(), 0.05 > required);
    // A bad port is refused and the probe keeps the last.
    let bad = PortSettings {
        mass: f32::NAN,
        ..port
    };
    assert!(probe.set_port(bad).is_err());
    assert_eq!(probe.port().settings(), port);
}
