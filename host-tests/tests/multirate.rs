//! The two-rate haptic loop: the device's ticks at 1 kHz against the local contact model
//! (`contact::local`), the coarse lobe with the volume terms stepped implicitly at 10 ms
//! with the coupling in its solve.

use springmesh::haptic_loop::{HapticLoop, HapticSettings};
use springmesh::port::PortSettings;
use springmesh::{Tool, Vec3};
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
    let mut loop2: TwoRate<
        139,
        { springmesh_host_tests::haptic::lobe_coarse::SPRINGS },
        { springmesh_host_tests::haptic::lobe_coarse::TETRAHEDRA },
    > = TwoRate::new(lobe, SETTINGS, RATIO);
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
        for (at, p) in &results {
            let off = (p.at4 / p.reference - 1.0).abs();
            println!(
                "  ({:.0}, {:.0}) mm: first {:.4} mm, 4 mm in {:.4} N, f64 {:.4} N ({:.1}%), {} empty",
                at.0 * 1e3,
                at.1 * 1e3,
                p.first * 1e3,
                p.at4,
                p.reference,
                off * 100.0,
                p.empty
            );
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

/// The coarse lobe's 139 nodes, springs and tetrahedra, for the two-rate loop's type.
type Coarse<'a> = TwoRate<
    'a,
    139,
    { springmesh_host_tests::haptic::lobe_coarse::SPRINGS },
    { springmesh_host_tests::haptic::lobe_coarse::TETRAHEDRA },
>;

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

/// Taps at 0.3 m/s, 4 mm deep from 2 mm above, 0.3 s apart, at the top's centre and 6 mm
/// off it, on the 3.5 and 30 kPa lobes, the device's limits [`DEVICE`]'s: each
/// down-stroke's first force within 0.5 mm of the settled surface, no tick of the down-stroke
/// after it without an upward force (no tunnelling), no force over 5 N, and no change over
/// the slew between ticks (the port's damper stays within the slew of the last output too).
///
/// The limit is the device's, in the haptic loop; the mesh's coupling is not limited. With
/// the limit inside the solve too, a tap at 3.5 kPa that reaches it within a step leaves the
/// two Newton iterations switching between the limited and the free push, and the step
/// throws the patch 8 mm out (with 32 CG iterations it diverges): see the notes of issue 35.
#[test]
fn multirate_taps_at_300_mm_s() {
    let speed = 0.3;
    for e in [3.5e3, 30e3] {
        let lobe = settled(e, GAIN, 0.01);
        for at in [(0.0, 0.0), (6e-3, 0.0)] {
            let (surface, _) = lobe.height(lobe.settled.positions(), at).unwrap();
            let mut two: Coarse = TwoRate::new(&lobe, SETTINGS, RATIO);
            two.haptic = HapticLoop::new(DEVICE, PortSettings::DEFAULT).unwrap();
            let dt = two.dt() as f64;
            let stroke = (6e-3 / (speed * dt)).round() as usize;
            let rest = (0.3 / dt).round() as usize;
            let (mut empty, mut late, mut largest, mut jump) = (0, 0.0f64, 0.0f32, 0.0f32);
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
                            empty += 1;
                        }
                    }
                    largest = largest.max(f.length());
                    jump = jump.max((f - last).length());
                    last = f;
                }
                let first = touched.expect("a force on the down-stroke") - surface;
                late = late.max(-first);
            }
            println!(
                "multirate taps at 0.3 m/s, {} kPa at ({:.0}, {:.0}) mm: 3 taps 4 mm deep, the first force at most {:.3} mm under the settled surface, down-stroke ticks after it without an upward force: {empty}; largest force {largest:.4} N of 5; largest change a tick {jump:.4} N of the 0.5 N slew",
                e / 1e3,
                at.0 * 1e3,
                at.1 * 1e3,
                late * 1e3
            );
            assert!(late <= 0.5e-3, "{late}");
            assert_eq!(empty, 0);
            assert!(largest <= 5.0, "{largest}");
            assert!(jump <= 0.5 * (1.0 + 1e-5), "{jump}");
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
        let mut two: Coarse = TwoRate::new(&lobe, SETTINGS, 4);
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
