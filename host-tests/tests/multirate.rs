//! The two-rate haptic loop: the device's ticks at 1 kHz against the local contact model
//! (`contact::local`), the coarse lobe with the volume terms stepped implicitly at 10 ms
//! with the coupling in its solve.

use springmesh::{Tool, Vec3};
use springmesh_host_tests::equilibrium::Problem;
use springmesh_host_tests::multirate::TwoRate;
use springmesh_host_tests::surface::{grid, Lobe, RADIUS};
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

fn press(lobe: &Lobe<139, 24>, at: (f64, f64)) -> Pressed {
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
            .map(|at| (at, press(&lobe, at)))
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
