//! The elementary-function backend keeps its documented error bound.

use springmesh::math::{cbrt, software_sqrt, sqrt, SQRT_REL_ERROR};

/// Inputs spread log-uniformly over `decades` decades from `lo`.
fn samples(lo: f64, decades: f64, n: usize) -> impl Iterator<Item = f32> {
    (0..n).map(move |i| (lo * 10f64.powf(decades * i as f64 / (n - 1) as f64)) as f32)
}

/// The worst relative error of `root` over eight decades.
fn worst_sqrt_error(root: fn(f32) -> f32) -> f64 {
    samples(1.0e-6, 8.0, 20_001)
        .map(|x| {
            let exact = (x as f64).sqrt();
            (root(x) as f64 - exact).abs() / exact
        })
        .fold(0.0, f64::max)
}

#[test]
fn sqrt_within_documented_bound_over_eight_decades() {
    for (name, root) in [
        ("sqrt", sqrt as fn(f32) -> f32),
        ("software_sqrt", software_sqrt),
    ] {
        let worst = worst_sqrt_error(root);
        assert!(
            worst <= SQRT_REL_ERROR as f64,
            "{name}: worst relative error {worst:e}"
        );
    }
}

/// On the host `sqrt` is the SSE instruction, correctly rounded: the same bits as f64's root
/// rounded to f32 (and as `libm::sqrtf`), which is what keeps the golden hashes.
#[test]
fn sqrt_is_correctly_rounded() {
    for x in samples(1.0e-30, 60.0, 100_001) {
        assert_eq!(
            sqrt(x).to_bits(),
            ((x as f64).sqrt() as f32).to_bits(),
            "{x:e}"
        );
    }
}

#[test]
fn sqrt_of_negative_is_nan_and_of_zero_is_zero() {
    for root in [sqrt as fn(f32) -> f32, software_sqrt] {
        assert!(root(-1.0).is_nan());
        assert_eq!(root(0.0), 0.0);
    }
}

#[test]
fn cbrt_within_a_few_ulp_over_the_tetrahedron_volume_range() {
    // Tetrahedron volumes from 1 mm^3 to 1 dm^3 (m^3).
    let mut worst = 0.0f64;
    for x in samples(1.0e-9, 6.0, 5_001) {
        let exact = (x as f64).cbrt();
        worst = worst.max((cbrt(x) as f64 - exact).abs() / exact);
    }
    assert!(worst <= 4.0e-7, "worst relative error {worst:e}");
}

#[test]
fn atan2_within_documented_bound_in_every_direction() {
    use springmesh::math::{atan2, ATAN2_ERROR};
    let mut worst = 0.0f64;
    for k in 0..100_000 {
        let angle = -std::f64::consts::PI + 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / 1e5;
        for r in [1e-6f64, 1.0, 3e4] {
            let (x, y) = ((r * angle.cos()) as f32, (r * angle.sin()) as f32);
            let want = (y as f64).atan2(x as f64);
            worst = worst.max((atan2(y, x) as f64 - want).abs());
        }
    }
    println!("atan2: worst error {worst:.2e} rad over 300,000 directions");
    assert!(worst <= ATAN2_ERROR as f64, "{worst}");
    assert_eq!(atan2(0.0, 0.0), 0.0);
    assert_eq!(atan2(0.0, 1.0), 0.0);
    assert!(atan2(f32::NAN, 1.0).is_nan());
    assert_eq!(atan2(-0.0, -1.0), -std::f32::consts::PI);
}
