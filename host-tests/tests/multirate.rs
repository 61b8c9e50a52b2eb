//! The two-rate haptic loop: the device's ticks at 1 kHz against the local contact model
//! (`contact::local`), the coarse lobe with the volume terms stepped implicitly at 10 ms
//! with the coupling in its solve.

use springmesh::haptic_loop::{HapticLoop, HapticSettings};
use springmesh::port::PortSettings;
use springmesh::{Tool, Vec3};
use springmesh_host_tests::device::{lowest, Axes, Device, Hand, Rig, Script, WEIGHT};
use springmesh_host_tests::equilibrium::Problem;
use springmesh_host_tests::multirate::TwoRate;
use springmesh_host_tests::surface::{grid, press, Lobe, RADIUS};
use springmesh_host_tests::tissue::{settled, SETTINGS};

/// The device's coupling (N/m), and its damper (N s/m).
const GAIN: (f32, f32) = (2000.0, 0.0);
const GRAVITY: Vec3 = Vec3::new(0.0, 0.0, -9.81);
/// Haptic ticks a 10 ms mesh step: 1 kHz.
const RATIO: usize = 10;

/// A press at `at` straight down at 5 mm/s from 1 mm above the settled surface to 8 mm below
/// it: how far (m) the sphere was from the surface at the first force, the force (N) 4 mm in
/// with the f64 equilibrium's under the mesh's coupling there, and the ticks after the first
/// contact with no force.
struct Pressed {
    first: f64,
    at4: f64,
    reference: f64,
    empty: usize,
}

fn slow_press(lobe: &Lobe<139, 24>, at: (f64, f64)) -> Pressed {
    let (surface, _) = lobe
        .height(lobe.settled.positions(), at)
        .expect("on the lobe");
    let mut loop2: TwoRate = TwoRate::new(lobe, SETTINGS, RATIO);
    let dt = loop2.dt() as f64;
    let ticks = (9e-3 / (5e-3 * dt)).ceil() as usize;
    let (mut first, mut at4, mut reference, mut empty) = (None, 0.0, 0.0, 0);
    for k in 0..=ticks {
        let bottom = surface + 1e-3 - k as f64 * 5e-3 * dt;
        let tool = Tool::new(
            Vec3::new(at.0 as f32, at.1 as f32, (bottom + RADIUS as f64) as f32),
            RADIUS,
        );
        let f = loop2.tick(tool).expect("a tick");
        assert!(f.is_finite());
        if f != Vec3::ZERO && first.is_none() {
            let centre = [at.0, at.1, bottom + RADIUS as f64];
            let gap =
                springmesh_host_tests::surface::distance(lobe, lobe.settled.positions(), centre)
                    - RADIUS as f64;
            first = Some(gap);
        } else if f == Vec3::ZERO && first.is_some() {
            empty += 1;
        }
        if at4 == 0.0 && bottom <= surface - 4e-3 {
            at4 = f.length() as f64;
            let p = Problem::new(lobe.mesh, GRAVITY, Some(&loop2.press.coupling));
            reference = p.push(&p.solve(loop2.press.state.positions()));
        }
    }
    Pressed {
        first: first.expect("a force"),
        at4,
        reference,
        empty,
    }
}

/// Slow presses over the top's 3 mm grid at 3.5 and 30 kPa: the first force with the sphere
/// within 0.1 mm of the settled surface, no point 4 mm in under half the mean, every point
/// within 10% of the f64 equilibrium under the same coupling, and no tick without force once
/// the tool has touched, down to 8 mm.
#[test]
fn multirate_slow_presses_over_the_top() {
    for e in [3.5e3, 30e3] {
        let lobe = settled(e, GAIN, 0.01);
        let results: Vec<((f64, f64), Pressed)> = grid()
            .into_iter()
            .map(|at| (at, slow_press(&lobe, at)))
            .collect();
        let mean = results.iter().map(|r| r.1.at4).sum::<f64>() / results.len() as f64;
        let (mut worst_first, mut worst_off, mut lowest, mut highest) =
            (0.0f64, 0.0f64, f64::MAX, 0.0f64);
        for (_, p) in &results {
            let off = (p.at4 / p.reference - 1.0).abs();
            worst_first = worst_first.max(p.first.abs());
            worst_off = worst_off.max(off);
            lowest = lowest.min(p.at4);
            highest = highest.max(p.at4);
        }
        println!(
            "multirate {} kPa, mesh 10 ms, haptic 1 kHz: {} points; first force within {:.4} mm of the settled surface; 4 mm in {:.4} N mean, {:.2} to {:.2} of it, within {:.1}% of the f64 equilibrium; ticks without force after the first contact: {}",
            e / 1e3,
            results.len(),
            worst_first * 1e3,
            mean,
            lowest / mean,
            highest / mean,
            worst_off * 100.0,
            results.iter().map(|r| r.1.empty).sum::<usize>()
        );
        for (at, p) in &results {
            assert!(p.first.abs() <= 1e-4, "{at:?} {}", p.first);
            assert!(p.at4 >= 0.5 * mean, "{at:?} {} {mean}", p.at4);
            assert!(
                (p.at4 / p.reference - 1.0).abs() <= 0.1,
                "{at:?} {} {}",
                p.at4,
                p.reference
            );
            assert_eq!(p.empty, 0, "{at:?}");
        }
    }
}

/// The tool at `(x, y)` with its sphere's bottom at height `bottom` (m).
fn tool_at(at: (f64, f64), bottom: f64) -> Tool {
    Tool::new(
        Vec3::new(at.0 as f32, at.1 as f32, (bottom + RADIUS as f64) as f32),
        RADIUS,
    )
}

/// The device's side for the taps: 1 kHz, a 5 N limit, a 0.5 N slew a tick.
const DEVICE: HapticSettings = HapticSettings {
    dt: 1.0e-3,
    max_force: 5.0,
    max_slew: 0.5,
};

/// What three taps gave: the deepest first force under the settled surface (m), the
/// down-stroke ticks after it without an upward force, the largest force (N) and the largest
/// change of force a tick (N).
struct Taps {
    late: f64,
    empty: usize,
    largest: f32,
    jump: f32,
}

/// Three taps at 0.3 m/s, 4 mm deep from 2 mm above, 0.3 s apart, at `at` on `lobe`, the
/// device's limits [`DEVICE`]'s and the mesh's coupling limited to `in_solve` (N).
fn taps(lobe: &Lobe<139, 24>, at: (f64, f64), in_solve: f32) -> Taps {
    let speed = 0.3;
    let mut lobe = lobe.clone();
    lobe.settings.max_force = in_solve;
    let (surface, _) = lobe.height(lobe.settled.positions(), at).unwrap();
    let mut two: TwoRate = TwoRate::new(&lobe, SETTINGS, RATIO);
    two.haptic = HapticLoop::new(DEVICE, PortSettings::DEFAULT).unwrap();
    let dt = two.dt() as f64;
    let stroke = (6e-3 / (speed * dt)).round() as usize;
    let rest = (0.3 / dt).round() as usize;
    let mut out = Taps {
        late: 0.0,
        empty: 0,
        largest: 0.0,
        jump: 0.0,
    };
    let mut last = Vec3::ZERO;
    for _ in 0..3 {
        let mut touched = None;
        for k in 0..2 * stroke + rest {
            let travel = k.min((2 * stroke).saturating_sub(k)) as f64;
            let bottom = surface + 2e-3 - travel * speed * dt;
            let f = two.tick(tool_at(at, bottom)).expect("a tick");
            if k <= stroke {
                if touched.is_none() && f != Vec3::ZERO {
                    touched = Some(bottom);
                } else if touched.is_some() && f.z <= 0.0 {
                    out.empty += 1;
                }
            }
            out.largest = out.largest.max(f.length());
            out.jump = out.jump.max((f - last).length());
            last = f;
        }
        let first = touched.expect("a force on the down-stroke") - surface;
        out.late = out.late.max(-first);
    }
    out
}

/// Taps at 0.3 m/s at the top's centre and 6 mm off it, on the 3.5 and 30 kPa lobes, the 5 N
/// limit in the mesh's solve as at the device: each down-stroke's first force within 0.5 mm
/// of the settled surface, no tick of the down-stroke after it without an upward force (no
/// tunnelling), no force over 5 N, and no change over the 0.5 N slew between ticks (the
/// port's damper stays within the slew of the last output too). Where the taps stay under
/// the limit (3.5 kPa, 1.3 N), the limit in the solve changes the largest force by under 5%:
/// a step whose prediction, the tool 3 mm ahead of the mesh, is over the limit must not let
/// the patch run free (it gave 4.75 N, the patch thrown 8 mm out, before the coupling's
/// stiffness stayed in the step's matrix at its limit).
#[test]
fn multirate_taps_at_300_mm_s() {
    for e in [3.5e3, 30e3] {
        let lobe = settled(e, GAIN, 0.01);
        for at in [(0.0, 0.0), (6e-3, 0.0)] {
            let t = taps(&lobe, at, DEVICE.max_force);
            let free = taps(&lobe, at, 1.0e6);
            println!(
                "multirate taps at 0.3 m/s, {} kPa at ({:.0}, {:.0}) mm: 3 taps 4 mm deep, the first force at most {:.3} mm under the settled surface, down-stroke ticks after it without an upward force: {}; largest force {:.4} N of 5 ({:.4} N with no limit in the solve); largest change a tick {:.4} N of the 0.5 N slew",
                e / 1e3,
                at.0 * 1e3,
                at.1 * 1e3,
                t.late * 1e3,
                t.empty,
                t.largest,
                free.largest,
                t.jump
            );
            assert!(t.late <= 0.5e-3, "{}", t.late);
            assert_eq!(t.empty, 0);
            assert!(t.largest <= 5.0, "{}", t.largest);
            assert!(t.jump <= 0.5 * (1.0 + 1e-5), "{}", t.jump);
            if e < 10e3 {
                assert!(free.largest < 0.5 * DEVICE.max_force);
                assert!((t.largest / free.largest - 1.0).abs() < 0.05);
            }
        }
    }
}

/// The two-rate loop against the one-rate one where both run: the springs-only 3.5 kPa lobe
/// the STM32F405 steps, its coupling (half the explicit step's ceiling at 1 ms), the mesh at
/// 1 ms (implicit, two-rate; position Verlet, one-rate) and the device at 4 kHz on the
/// two-rate side. Slow presses over the 3 mm grid: 4 mm in, every point within 10%.
#[test]
fn multirate_agrees_with_the_one_rate_loop() {
    let lobe = Lobe::new();
    let (mut worst, mut mean) = (0.0f64, 0.0f64);
    let points = grid();
    for &at in &points {
        let (surface, _) = lobe.height(lobe.settled.positions(), at).unwrap();
        let one = press(&lobe, at, surface + 1e-3, surface - 4e-3, 5e-3);
        let explicit = one.last().unwrap().force.length() as f64;
        let mut two: TwoRate = TwoRate::new(&lobe, SETTINGS, 4);
        let dt = two.dt() as f64;
        let mut f = Vec3::ZERO;
        for k in 0..=(5e-3 / (5e-3 * dt)).ceil() as usize {
            f = two
                .tick(tool_at(at, surface + 1e-3 - k as f64 * 5e-3 * dt))
                .unwrap();
        }
        let off = f.length() as f64 / explicit - 1.0;
        worst = worst.max(off.abs());
        mean += explicit / points.len() as f64;
        assert!(
            off.abs() <= 0.1,
            "{at:?}: two-rate {} N, one-rate {explicit} N",
            f.length()
        );
    }
    println!(
        "multirate against the one-rate loop, springs-only 3.5 kPa, mesh 1 ms, device 4 kHz, coupling {:.1} N/m: {} points 4 mm in, one-rate {mean:.4} N mean, the two-rate within {:.1}% of it point by point",
        lobe.settings.stiffness,
        points.len(),
        worst * 100.0
    );
}

/// The device's force (N) at the end of holds at the top's centre of `lobe`, pressed at
/// 2 mm/s to each of `depths` (m) below the settled surface and held there 2 s, with the
/// tissue's own push there (the f64 equilibrium of the last mesh step's contact through a
/// 1e7 N/m coupling: none in series).
fn holds(lobe: &Lobe<139, 24>, depths: &[f64]) -> Vec<(f64, f64)> {
    let (top, _) = lobe.height(lobe.settled.positions(), (0.0, 0.0)).unwrap();
    let mut two: TwoRate = TwoRate::new(lobe, SETTINGS, RATIO);
    let dt = two.dt() as f64;
    let mut d = 0.0f64;
    let mut out = Vec::new();
    for &depth in depths {
        let mut f = Vec3::ZERO;
        let travel = ((depth - d).abs() / (2e-3 * dt)).ceil() as usize;
        for _ in 0..travel + (2.0 / dt) as usize {
            d = if d < depth {
                (d + 2e-3 * dt).min(depth)
            } else {
                depth
            };
            f = two.tick(tool_at((0.0, 0.0), top - d)).unwrap();
        }
        let own = Problem::new(lobe.mesh, GRAVITY, Some(&two.press.coupling)).with_stiffness(1e7);
        out.push((
            f.length() as f64,
            own.push(&own.solve(two.press.state.positions())),
        ));
    }
    out
}

/// Transparency through the two-rate loop: holds 0.1 mm either side of 4 mm at the top, the
/// stiffness felt within 5% of the tissue's own in series with the 2 kN/m coupling,
/// `k K / (k + K)`: the local model adds no compliance of its own. The issue asks 0.9 of
/// the tissue's own at 3.5 kPa; the series law itself allows `k / (k + K)`, 0.9 only for a
/// tissue under 222 N/m, and the printed ratio is what 2 kN/m gives.
#[test]
fn multirate_transparency_through_2_kn_per_m() {
    for e in [3.5e3, 30e3] {
        let lobe = settled(e, GAIN, 0.01);
        let h = holds(&lobe, &[3.9e-3, 4.1e-3]);
        let felt = (h[1].0 - h[0].0) / 2e-4;
        let own = (h[1].1 - h[0].1) / 2e-4;
        let k = GAIN.0 as f64;
        let series = k * own / (k + own);
        println!(
            "multirate transparency, {} kPa, 4 mm in at the top, mesh 10 ms, device 1 kHz: felt {felt:.1} N/m of the tissue's {own:.1} N/m, {:.3} of it; in series with {k} N/m: {series:.1} N/m, felt {:.3} of that",
            e / 1e3,
            felt / own,
            felt / series
        );
        assert!((felt / series - 1.0).abs() < 0.05, "{felt} {series}");
    }
}

/// Pressed from below where the lobe is held (its underside, the patch all pinned) through
/// the two-rate loop: the mesh gives nothing (compliance 0), and the device feels the
/// coupling itself, at least 1,800 N/m of its 2 kN/m.
#[test]
fn multirate_held_underside_is_a_wall() {
    let lobe = settled(3.5e3, GAIN, 0.01);
    let bottom = lobe.underside() as f64;
    let mut two: TwoRate = TwoRate::new(&lobe, SETTINGS, RATIO);
    let mut force = |depth: f64| {
        let mut f = Vec3::ZERO;
        for _ in 0..500 {
            let tool = Tool::new(
                Vec3::new(0.0, 0.0, (bottom - RADIUS as f64 + depth) as f32),
                RADIUS,
            );
            f = two.tick(tool).unwrap();
        }
        f
    };
    let _ = force(0.5e-3);
    let (a, b) = (force(0.9e-3), force(1.1e-3));
    let pinned = two
        .press
        .coupling
        .shares()
        .iter()
        .all(|s| lobe.mesh.inverse_masses()[s.node as usize] == 0.0);
    let felt = (a.length() - b.length()).abs() as f64 / 2e-4;
    let w = two.haptic.model().compliance();
    println!(
        "multirate, the held underside 1 mm in: {:.4} N down, felt {felt:.0} N/m, the model's compliance {w:e} m/N, every patch node pinned: {pinned}",
        b.length()
    );
    assert!(pinned && b.z < 0.0);
    assert!(felt >= 1800.0, "{felt}");
}

/// A mesh task that overruns, taking 3 mesh periods a step: a press 4 mm in at 20 mm/s and
/// out again at the top's centre of the 3.5 kPa lobe, the device at 1 kHz with a 0.05 N
/// slew, rendering the last model meanwhile: the force never changes by more than the slew a
/// tick, and the port's observed energy never goes below -1e-6 J. (On the host the mesh step
/// runs between ticks: that no haptic period is missed is the RTIC firmware's to show.)
#[test]
fn multirate_overrun_renders_the_last_model() {
    let lobe = settled(3.5e3, GAIN, 0.01);
    /// The press's speed (m/s).
    const SPEED: f64 = 0.02;
    let (top, _) = lobe.height(lobe.settled.positions(), (0.0, 0.0)).unwrap();
    let device = HapticSettings {
        max_slew: 0.05,
        ..DEVICE
    };
    for overrun in [1, 3] {
        let mut two: TwoRate = TwoRate::new(&lobe, SETTINGS, RATIO);
        two.haptic = HapticLoop::new(device, PortSettings::DEFAULT).unwrap();
        two.overrun = overrun;
        let dt = two.dt() as f64;
        let stroke = (5e-3 / (SPEED * dt)).round() as usize;
        let (mut jump, mut lowest, mut largest, mut last) = (0.0f32, 0.0f32, 0.0f32, Vec3::ZERO);
        for k in 0..2 * stroke {
            let travel = k.min(2 * stroke - k) as f64 * SPEED * dt;
            let f = two.tick(tool_at((0.0, 0.0), top + 1e-3 - travel)).unwrap();
            assert!(f.is_finite());
            jump = jump.max((f - last).length());
            lowest = lowest.min(two.haptic.port().energy());
            largest = largest.max(f.length());
            last = f;
        }
        println!(
            "multirate, a mesh step taking {overrun} of its 10 ms periods, a press 4 mm in and out at 20 mm/s: largest force {largest:.4} N, largest change a tick {jump:.4} N of the 0.05 N slew, lowest observed port energy {lowest:e} J"
        );
        assert!(jump <= 0.05 * (1.0 + 1e-5), "{jump}");
        assert!(lowest >= -1e-6, "{lowest}");
    }
}

/// The device and hand of `springmesh_host_tests::device` through the two-rate loop on the
/// 3.5 kPa lobe with the volume terms, the mesh at 10 ms: device rates of 1 and 4 kHz,
/// couplings of 500, 1,000 and 2,000 N/m, delays of 0 to 2 ticks, a light 1-DOF device and a
/// heavy 3-DOF one, the port told the true mass. Each run a random wander of a firm hand for
/// 2 s and a hold for 1 s: the observed port energy never below -1e-6 J, no force over the
/// 5 N limit, and the hold dies out (its last 10% under 1% of its first 10% in kinetic
/// energy). And the light device pressed 4 mm in by a loose hand that lets go at 1 s, its
/// gravity 0.1 N short: it comes to rest on the tissue the same way.
#[test]
fn multirate_passivity_over_rates_couplings_and_delays() {
    let base = settled(3.5e3, GAIN, 0.01);
    let devices = [
        Device::LIGHT,
        Device {
            axes: Axes::Three,
            ..Device::HEAVY
        },
    ];
    let (mut runs, mut ticks, mut strongest) = (0usize, 0usize, 0.0f32);
    let (mut worst_observed, mut worst_measured, mut worst_hold, mut worst_rest) =
        (f64::INFINITY, f64::INFINITY, 0.0f64, 0.0f64);
    for ratio in [10, 40] {
        let per_second = ratio * 100;
        for k in [500.0, 1000.0, 2000.0] {
            let mut lobe = base.clone();
            lobe.settings.stiffness = k;
            lobe.settings.max_force = 5.0;
            lobe.settings.max_slew = 0.5;
            for delay in 0..=2 {
                let what = |d: &str| format!("{} kHz, {k} N/m, delay {delay}, {d}", ratio / 10);
                for (n, device) in devices.iter().enumerate() {
                    let mut rig = Rig::new(&lobe, *device, Hand::FIRM, delay);
                    rig.rate = ratio;
                    let seed = (ratio * 100 + delay * 10 + n) as u64;
                    let script = Script::Random { seed, hold: 2.0 };
                    let trace = rig.run_two_rate(&lobe, script, 3 * per_second);
                    let (observed, measured) = lowest(&trace);
                    let held = trace.hold.expect("a hold");
                    let (first, last) = trace.decay(held);
                    let fmax = trace.force.iter().map(|f| f.length()).fold(0.0, f32::max);
                    let what = what(&format!("{:?}", device.axes));
                    assert!(observed >= -1e-6, "{what}: observed {observed:e} J");
                    assert!(fmax <= 5.0, "{what}: |F| {fmax}");
                    assert!(last < 0.01 * first, "{what}: hold {first:e} -> {last:e} J");
                    worst_observed = worst_observed.min(observed);
                    worst_measured = worst_measured.min(measured);
                    worst_hold = worst_hold.max(last / first);
                    strongest = strongest.max(fmax);
                    runs += 1;
                    ticks += trace.force.len();
                }
                let mut rig = Rig::new(
                    &lobe,
                    Device {
                        weight: WEIGHT,
                        ..Device::LIGHT
                    },
                    Hand::LOOSE,
                    delay,
                );
                rig.rate = ratio;
                let trace = rig.run_two_rate(&lobe, Script::Release { at: 1.0 }, 4 * per_second);
                let (observed, _) = lowest(&trace);
                let (first, last) = trace.decay(per_second);
                let what = what("let go");
                assert!(observed >= -1e-6, "{what}: observed {observed:e} J");
                assert!(last < 0.01 * first, "{what}: {first:e} -> {last:e} J");
                worst_observed = worst_observed.min(observed);
                worst_rest = worst_rest.max(last / first);
                runs += 1;
                ticks += trace.force.len();
            }
        }
    }
    println!(
        "multirate passivity, 3.5 kPa, mesh 10 ms, device 1 and 4 kHz, couplings 500 to 2,000 N/m, delays 0 to 2: {runs} runs, {ticks} device ticks, forces up to {strongest:.3} N; port energy at least {worst_observed:.3e} J observed, {worst_measured:.3e} J measured; a hold's last 10% at most {worst_hold:.2e} of its first 10% in kinetic energy; a device let go of, at most {worst_rest:.2e}"
    );
}

/// The two tasks' schedule on the stiff lobe (30 kPa, volume terms, a 2 kN/m coupling): the
/// mesh at 20 Hz a mesh period behind the device, which ticks at 1 kHz on the last model.
/// The force held at the end agrees with the one-rate 10 ms run's held force, and once
/// touched no tick is without force. The mesh takes the contact within a margin of the
/// surface, so the device has the surface's model before it gets there: its force comes in
/// smoothly, at a tenth of the slew a tick at most (taken at first touch, the contact's first
/// model would come a mesh period late, the tool by then half a millimetre in, and its force
/// would jump by the whole slew).
#[test]
fn multirate_pipelined_stiff_lobe_holds_the_one_rate_force() {
    use springmesh_scenarios::stiff::{self, Stiff, DEVICE};
    let mut s: Box<Stiff> = Box::default();
    let (_, one_rate) = stiff::run(&mut s).unwrap();
    let mut forces = Vec::new();
    let (_, pipelined) = stiff::run_pipelined_with(&mut s, |f| forces.push(f)).unwrap();
    let ratio = pipelined.length() / one_rate.length();
    let jump = forces
        .windows(2)
        .map(|w| (w[1] - w[0]).length())
        .fold(0.0f32, f32::max);
    let first = forces.iter().position(|f| *f != Vec3::ZERO).unwrap();
    let zero = forces[first..].iter().filter(|f| **f == Vec3::ZERO).count();
    println!(
        "pipelined (mesh 50 ms, 20 Hz, a period behind; device 1 kHz): held force {:.4} N, one rate at 10 ms {:.4} N, ratio {ratio:.4}; first force at tick {first}, {zero} ticks without force after it; largest change a tick {:.1} mN (slew {:.0} mN)",
        pipelined.length(),
        one_rate.length(),
        jump * 1e3,
        DEVICE.max_slew * 1e3
    );
    assert!((ratio - 1.0).abs() < 0.05);
    assert!(jump <= 0.1 * DEVICE.max_slew);
    assert_eq!(zero, 0);
}
