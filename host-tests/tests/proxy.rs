//! Proxy contact (`springmesh::contact`) on the coarse lobe the STM32F405 loop steps, with
//! the haptic loop's settings (half the stiffest stable coupling at 1 ms, position Verlet,
//! gravity), the lobe settled first: presses at every point of a 3 mm grid over its top and at
//! the centroids, edge midpoints and corners of its top triangles, and a slide across it.

use springmesh::contact::{Boundary, BoundaryBuffer};
use springmesh::mesh::{Split, TetBox, TetSource};
use springmesh::{Error, Material, Tool, Vec3};
use springmesh_host_tests::surface::{distance, press, Lobe, Sample, RADIUS};

/// Points of a 3 mm grid within 12.4 mm of the top's axis (57 points).
fn grid() -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for i in -4i32..=4 {
        for j in -4i32..=4 {
            if i * i + j * j <= 17 {
                out.push((i as f64 * 3e-3, j as f64 * 3e-3));
            }
        }
    }
    out
}

/// Centroids, edge midpoints and corners of the boundary triangles of the top (every corner
/// above z = 12 mm at rest), in (x, y).
fn features(lobe: &Lobe) -> Vec<(&'static str, (f64, f64))> {
    let x = lobe.mesh.rest_positions();
    let mut out: Vec<(&'static str, (f64, f64))> = Vec::new();
    let boundary = lobe.boundary();
    let mut push = |what, p: Vec3| {
        let q = (p.x as f64, p.y as f64);
        if !out
            .iter()
            .any(|(_, o)| (o.0 - q.0).abs() < 1e-6 && (o.1 - q.1).abs() < 1e-6)
        {
            out.push((what, q));
        }
    };
    for tri in boundary.triangles() {
        let c = tri.map(|i| x[i as usize]);
        if c.iter().any(|p| p.z < 0.012) {
            continue;
        }
        push("centroid", (c[0] + c[1] + c[2]) * (1.0 / 3.0));
        for e in 0..3 {
            push("edge midpoint", (c[e] + c[(e + 1) % 3]) * 0.5);
            push("vertex", c[e]);
        }
    }
    out
}

/// What a press gave: the gap (m) between the tool's sphere and the settled surface at the
/// first force (negative: inside), and the force (N) 4 mm in.
struct Pressed {
    first: f64,
    at4: f64,
}

fn pressed(lobe: &Lobe, at: (f64, f64), samples: &[Sample], surface: f64) -> Pressed {
    let first = samples
        .iter()
        .find(|s| s.force != Vec3::ZERO)
        .map_or(f64::NAN, |s| {
            let centre = [at.0, at.1, s.bottom + RADIUS as f64];
            let d = distance(lobe, lobe.settled.positions(), centre);
            // The centre is above the surface until the sphere is more than r in.
            d - RADIUS as f64
        });
    let at4 = samples
        .iter()
        .min_by(|a, b| {
            let da = (a.bottom - (surface - 4e-3)).abs();
            let db = (b.bottom - (surface - 4e-3)).abs();
            da.total_cmp(&db)
        })
        .map_or(0.0, |s| s.force.length() as f64);
    Pressed { first, at4 }
}

/// A slow press (5 mm/s) straight down to 8 mm below the rest surface, at every point of the
/// grid and of the top triangles: the first force comes with the tool's sphere within 0.1 mm
/// of the surface as it lies settled (its nearest point, not the one below the axis: on a slope
/// the sphere touches first off its axis), and the force 4 mm in (the tool's lowest point 4 mm
/// below the settled surface over its axis) is nowhere below half the mean: no soft spots.
#[test]
fn proxy_slow_presses_feel_the_surface_everywhere_on_the_top() {
    let lobe = Lobe::new();
    let points: Vec<(&str, (f64, f64))> = grid()
        .into_iter()
        .map(|p| ("grid", p))
        .chain(features(&lobe))
        .collect();
    let mut results = Vec::new();
    let debug = std::env::var_os("PROXY_DEBUG").is_some();
    for (what, at) in &points {
        let (settled, _) = lobe.height(lobe.settled.positions(), *at).expect("on the lobe");
        let (rest, _) = lobe.height(lobe.mesh.rest_positions(), *at).unwrap();
        let samples = press(&lobe, *at, settled + 1e-3, rest - 8e-3, 5e-3);
        let p = pressed(&lobe, *at, &samples, settled);
        if debug {
            println!(
                "{what} ({:.1}, {:.1}) mm: surface {:.3} mm, first {:.4} mm, at 4 mm {:.4} N",
                at.0 * 1e3,
                at.1 * 1e3,
                settled * 1e3,
                p.first * 1e3,
                p.at4
            );
        }
        results.push((*what, *at, settled, p));
    }
    let mean = results.iter().map(|r| r.3.at4).sum::<f64>() / results.len() as f64;
    let (mut worst_first, mut lowest) = (0.0f64, f64::MAX);
    for (what, at, _, p) in &results {
        let off = p.first.abs();
        worst_first = worst_first.max(off);
        lowest = lowest.min(p.at4);
        assert!(
            off <= 1e-4,
            "{what} at ({:.1}, {:.1}) mm: first force with the tool {:.3} mm from the surface",
            at.0 * 1e3,
            at.1 * 1e3,
            p.first * 1e3
        );
        assert!(
            p.at4 >= 0.5 * mean,
            "{what} at ({:.1}, {:.1}) mm: {:.4} N at 4 mm, mean {mean:.4} N",
            at.0 * 1e3,
            at.1 * 1e3,
            p.at4
        );
    }
    let highest = results.iter().map(|r| r.3.at4).fold(0.0, f64::max);
    println!(
        "proxy presses: {} points ({} grid, {} on the top triangles); first force within {:.4} mm of the settled surface; at 4 mm {:.4} N mean, {:.4} to {:.4} N ({:.2} to {:.2} of the mean)",
        results.len(),
        grid().len(),
        results.len() - grid().len(),
        worst_first * 1e3,
        mean,
        lowest,
        highest,
        lowest / mean,
        highest / mean
    );
}

/// Device and mesh forces sum to zero on every tick of a press; a bad tool is an error, zero
/// force and the probe's mesh forces removed.
#[test]
fn proxy_forces_balance_and_bad_tools_are_refused() {
    let lobe = Lobe::new();
    let boundary = lobe.boundary();
    let mut state = lobe.settled.clone();
    let mut probe = lobe.probe();
    let (top, _) = lobe.height(state.positions(), (0.001, 0.002)).unwrap();
    for k in 0..800 {
        let bottom = top + 1e-3 - k as f64 * 1e-5;
        let tool = Tool::new(
            Vec3::new(0.001, 0.002, (bottom + RADIUS as f64) as f32),
            RADIUS,
        );
        let f = probe
            .surface_tick(&lobe.mesh, &boundary, &state, tool)
            .unwrap();
        let mut sum = [f.x as f64, f.y as f64, f.z as f64];
        for (_, m) in probe.mesh_forces() {
            sum[0] += m.x as f64;
            sum[1] += m.y as f64;
            sum[2] += m.z as f64;
        }
        let worst = sum.iter().fold(0.0f64, |a, s| a.max(s.abs()));
        assert!(worst <= 1e-6 * f.length() as f64 + 1e-12, "tick {k}: {worst:e} N");
        springmesh::Integrator::step(
            &mut springmesh::PositionVerlet,
            &lobe.mesh,
            &(&lobe.loads, &*probe),
            &mut state,
            1e-3,
        )
        .unwrap();
    }
    assert!(probe.contact().is_some() && probe.force().length() > 0.0);
    for bad in [
        Tool::new(Vec3::new(f32::NAN, 0.0, 0.0), RADIUS),
        Tool::new(Vec3::new(0.0, 0.0, 0.01), -1.0),
        Tool::new(Vec3::new(1e30, 1e30, 0.0), RADIUS),
    ] {
        let r = probe.surface_tick(&lobe.mesh, &boundary, &state, bad);
        assert!(r.is_err(), "{bad:?}");
        assert_eq!(probe.force(), Vec3::ZERO);
        assert!(probe.mesh_forces().all(|(_, f)| f == Vec3::ZERO));
        assert!(probe.contact().is_none());
    }
}

/// The boundary is checked when lent: a box's is closed and outward; the same triangles
/// with a neighbour dropped are open, and a table naming a node past the mesh is refused.
#[test]
fn proxy_boundaries_are_checked_when_lent() {
    const BOX: TetBox = TetBox::new([3, 2, 2], 0.01, Split::Five);
    let mut b: Box<springmesh::mesh::MeshBuffer<36, 200, 60>> = Box::default();
    BOX.build(&Material::LIVER, &mut *b).unwrap();
    let mut surface: BoundaryBuffer<64> = BoundaryBuffer::new();
    BOX.boundary(&mut surface).unwrap();
    let mesh = b.mesh();
    let boundary = surface.boundary(&mesh).unwrap();
    // 2 (3 x 2 + 3 x 2 + 2 x 2) faces of cells, two triangles each.
    assert_eq!(boundary.len(), 64);
    let tris = boundary.triangles().to_vec();
    let mut open = boundary.neighbours().to_vec();
    open[5][1] = springmesh::contact::NO_NEIGHBOUR;
    assert_eq!(
        Boundary::new(&tris, &open, &mesh).err(),
        Some(Error::OpenBoundary)
    );
    let mut far = tris.clone();
    far[0][0] = 36;
    assert_eq!(
        Boundary::new(&far, boundary.neighbours(), &mesh).err(),
        Some(Error::IndexOutOfRange)
    );
    // A full buffer is refused, and left as it was.
    assert_eq!(BOX.boundary(&mut surface), Err(Error::Duplicate));
    assert_eq!(surface.len(), 64);
    let mut small: BoundaryBuffer<10> = BoundaryBuffer::new();
    assert_eq!(
        BOX.boundary(&mut small),
        Err(Error::CapacityExceeded(springmesh::Capacity::Triangles))
    );
    assert!(small.is_empty());
}
