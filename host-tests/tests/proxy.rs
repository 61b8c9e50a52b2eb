//! Proxy contact (`springmesh::contact`) on the coarse lobe the STM32F405 loop steps, with
//! the haptic loop's settings (half the stiffest stable coupling at 1 ms, position Verlet,
//! gravity), the lobe settled first: presses at every point of a 3 mm grid over its top and at
//! the centroids, edge midpoints and corners of its top triangles, and a slide across it.

use springmesh::contact::{Boundary, BoundaryBuffer};
use springmesh::mesh::{Split, TetBox, TetSource};
use springmesh::{Error, Material, Tool, Vec3};
use springmesh_host_tests::surface::{distance, grid, press, static_press, Lobe, Sample, RADIUS};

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

fn pressed<const M: usize, const G: usize>(
    lobe: &Lobe<M, G>,
    at: (f64, f64),
    samples: &[Sample],
    surface: f64,
) -> Pressed {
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
        let (settled, _) = lobe
            .height(lobe.settled.positions(), *at)
            .expect("on the lobe");
        let (rest, _) = lobe.height(lobe.mesh.rest_positions(), *at).unwrap();
        let samples = press(&lobe, *at, settled + 1e-3, rest - 8e-3, 5e-3);
        let p = pressed(&lobe, *at, &samples, settled);
        let reference = static_press(&lobe, *at, settled - 4e-3).expect("a contact");
        if debug {
            println!(
                "{what} ({:.1}, {:.1}) mm: surface {:.3} mm, first {:.4} mm, at 4 mm {:.4} N, static {reference:.4} N",
                at.0 * 1e3,
                at.1 * 1e3,
                settled * 1e3,
                p.first * 1e3,
                p.at4
            );
        }
        results.push((*what, *at, reference, p));
    }
    let mean = results.iter().map(|r| r.3.at4).sum::<f64>() / results.len() as f64;
    let (mut worst_first, mut lowest) = (0.0f64, f64::MAX);
    let mut worst_static = 0.0f64;
    for (what, at, reference, p) in &results {
        let off = (p.at4 / reference - 1.0).abs();
        worst_static = worst_static.max(off);
        assert!(
            off <= 0.2,
            "{what} at ({:.1}, {:.1}) mm: {:.4} N at 4 mm, the static solve {reference:.4} N",
            at.0 * 1e3,
            at.1 * 1e3,
            p.at4
        );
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
        "proxy memory: Probe<24> {} B, of which its contact {} B, its friction anchor {} B, its settings {} B and its device port {} B; the boundary 12 B a triangle ({} for the coarse lobe)",
        std::mem::size_of::<springmesh::Probe<24>>(),
        std::mem::size_of::<Option<springmesh::contact::Contact>>(),
        std::mem::size_of::<springmesh::contact::Anchor>() + 1,
        std::mem::size_of::<springmesh::contact::ProxySettings>(),
        std::mem::size_of::<springmesh::port::Port>(),
        lobe.boundary().len(),
    );
    println!(
        "proxy presses: {} points ({} grid, {} on the top triangles); first force within {:.4} mm of the settled surface; at 4 mm {:.4} N mean, {:.4} to {:.4} N ({:.2} to {:.2} of the mean), within {:.1}% of the static f64 solve",
        results.len(),
        grid().len(),
        results.len() - grid().len(),
        worst_first * 1e3,
        mean,
        lowest,
        highest,
        lowest / mean,
        highest / mean,
        worst_static * 100.0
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
        let (worst, _) = springmesh_host_tests::imbalance(&probe, f);
        assert!(
            worst <= 1e-6 * f.length() as f64 + 1e-12,
            "tick {k}: {worst:e} N"
        );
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
    // A probe with fewer slots than the surface's widest patch would cut the patch short,
    // and a patch cut short jumps: refused, every tick, at zero force.
    assert_eq!(boundary.widest_patch(), 18);
    let mut small: Box<springmesh::Probe<17>> = Box::default();
    let mut scratch = lobe.at_rest();
    small
        .configure(lobe.settings, &lobe.mesh, &mut scratch)
        .unwrap();
    let inside = Tool::new(
        Vec3::new(0.001, 0.002, (top - 2e-3 + RADIUS as f64) as f32),
        RADIUS,
    );
    assert_eq!(
        small.surface_tick(&lobe.mesh, &boundary, &state, inside),
        Err(Error::ProbeTooSmall {
            needed: boundary.widest_patch() as u16
        })
    );
    assert_eq!(small.force(), Vec3::ZERO);
    assert_eq!(small.mesh_forces().count(), 0);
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

/// A slide across the top at 3 mm depth and 0.1 m/s, shading on: the tool's lowest point
/// follows the settled surface 3 mm under it, from x = -10 mm to +10 mm at y = 1 mm, after a
/// slow press to that depth. Across every edge it crosses, the force turns by at most 10
/// degrees a tick and never drops to zero.
#[test]
fn proxy_slide_turns_smoothly_across_edges() {
    let lobe = Lobe::new();
    let boundary = lobe.boundary();
    let mut state = lobe.settled.clone();
    let mut probe = lobe.probe();
    let y = 1e-3;
    let path = |x: f64| -> f64 {
        let (z, _) = lobe.height(lobe.settled.positions(), (x, y)).unwrap();
        z - 3e-3 + RADIUS as f64
    };
    let mut tick =
        |x: f64, z: f64, state: &mut springmesh::State<{ springmesh_host_tests::surface::N }>| {
            let tool = Tool::new(Vec3::new(x as f32, y as f32, z as f32), RADIUS);
            let f = probe
                .surface_tick(&lobe.mesh, &boundary, state, tool)
                .unwrap();
            springmesh::Integrator::step(
                &mut springmesh::PositionVerlet,
                &lobe.mesh,
                &(&lobe.loads, &*probe),
                state,
                1e-3,
            )
            .unwrap();
            (f, probe.contact().map(|c| c.triangle))
        };
    // Down at 5 mm/s from 1 mm above to 3 mm in, then 200 ms of hold.
    let (x0, z0) = (-10e-3, path(-10e-3));
    for k in 0..=800 {
        tick(x0, z0 + 4e-3 - k as f64 * 5e-6, &mut state);
    }
    for _ in 0..200 {
        tick(x0, z0, &mut state);
    }
    let (mut worst, mut weakest, mut crossings) = (0.0f64, f64::MAX, 0);
    let (mut last, mut last_tri) = tick(x0, z0, &mut state);
    for k in 1..=200 {
        let x = x0 + k as f64 * 1e-4;
        let (f, tri) = tick(x, path(x), &mut state);
        let cos = (f.dot(last) / (f.length() * last.length())).clamp(-1.0, 1.0) as f64;
        let turn = cos.acos().to_degrees();
        worst = worst.max(turn);
        weakest = weakest.min(f.length() as f64);
        crossings += usize::from(tri != last_tri);
        assert!(
            f.length() > 0.0,
            "tick {k} at x = {:.1} mm: no force",
            x * 1e3
        );
        assert!(
            turn <= 10.0,
            "tick {k} at x = {:.1} mm: turned {turn:.2} degrees",
            x * 1e3
        );
        (last, last_tri) = (f, tri);
    }
    println!(
        "proxy slide: 20 mm at 0.1 m/s, 3 mm deep, {crossings} contact triangles crossed; largest turn {worst:.2} degrees a tick, weakest force {weakest:.4} N"
    );
    assert!(crossings >= 2, "the slide crossed {crossings} edges");
}

/// A tool pressed 3 mm in (at 20 mm/s) and then held still, at every point of the grid and
/// of the top triangles, at the largest coupling the settings accept: the tissue settles.
/// The force's swing (largest less smallest magnitude) over the eighth second is under
/// 1 mN and under half that over the fourth: the ringing dies out, at the tissue's own
/// slow rate. A patch that jumps as the contact point crosses an edge (or is cut short by
/// the probe's capacity) rings the tissue on and on under a still tool instead: up to 66 mN
/// of swing, at about 30 Hz, with the patch of earlier versions.
#[test]
fn proxy_a_tool_held_still_settles() {
    let lobe = Lobe::new();
    let boundary = lobe.boundary();
    let points: Vec<(f64, f64)> = grid()
        .into_iter()
        .chain(features(&lobe).into_iter().map(|(_, at)| at))
        .collect();
    let (mut worst, mut at_worst, mut mean, mut slowest) = (0.0f32, (0.0, 0.0), 0.0f32, 0.0f32);
    for &at in &points {
        let (top, _) = lobe.height(lobe.settled.positions(), at).unwrap();
        let mut state = lobe.settled.clone();
        let mut probe = lobe.probe();
        let (mut lo, mut hi) = (f32::INFINITY, 0.0f32);
        let mut fourth = 0.0f32;
        for k in 0..8000 {
            let bottom = top + 2e-3 - (0.02 * k as f64 * 1e-3).min(5e-3);
            let centre = Vec3::new(at.0 as f32, at.1 as f32, (bottom + RADIUS as f64) as f32);
            let f = probe
                .surface_tick(&lobe.mesh, &boundary, &state, Tool::new(centre, RADIUS))
                .unwrap();
            springmesh::Integrator::step(
                &mut springmesh::PositionVerlet,
                &lobe.mesh,
                &(&lobe.loads, &*probe),
                &mut state,
                lobe.dt,
            )
            .unwrap();
            if (3000..4000).contains(&k) || k >= 7000 {
                (lo, hi) = (lo.min(f.length()), hi.max(f.length()));
            }
            if k == 3999 {
                fourth = hi - lo;
                (lo, hi) = (f32::INFINITY, 0.0);
            }
        }
        assert!(hi > 0.0, "at {at:?}: no contact");
        mean += hi / points.len() as f32;
        let eighth = hi - lo;
        assert!(
            eighth < 0.5 * fourth || eighth < 1e-5,
            "at {at:?}: swing {fourth} N over the fourth second, {eighth} N over the eighth"
        );
        slowest = slowest.max(eighth / fourth);
        if eighth > worst {
            (worst, at_worst) = (eighth, at);
        }
    }
    println!(
        "proxy held still 3 mm in at {} points, {:.1} N/m: the force's swing over the eighth second at most {:.3} mN (at x {:.0} mm, y {:.0} mm) and {:.2} of the fourth's at most; the force {:.1} mN on average",
        points.len(),
        lobe.settings.stiffness,
        worst * 1e3,
        at_worst.0 * 1e3,
        at_worst.1 * 1e3,
        slowest,
        mean * 1e3
    );
    assert!(worst < 1e-3, "swing {worst} N at {at_worst:?}");
}

/// The widest reaction patch the coarse lobe gives on its own over the top (m): `PATCH`
/// longest edges of its widest top triangle.
fn widest_own_patch(lobe: &Lobe<{ springmesh_host_tests::surface::N }, 1024>) -> f32 {
    let x = lobe.mesh.rest_positions();
    lobe.boundary()
        .triangles()
        .iter()
        .map(|t| t.map(|i| x[i as usize]))
        .filter(|c| c.iter().all(|p| p.z >= 0.012))
        .map(|c| {
            let longest = (0..3).map(|e| (c[e] - c[(e + 1) % 3]).length());
            springmesh::contact::proxy::PATCH * longest.fold(0.0, f32::max)
        })
        .fold(0.0, f32::max)
}

/// The same presses on the 840-node sample lobe (its tables, pinned as the coarse lobe is,
/// below z = -8 mm), at a step it accepts the coarse lobe's coupling at (half its safe step
/// or less), both lobes' reactions spread over the same reach: the coarse lobe's widest own
/// patch over the top. The fine lobe feels its surface at every grid point (the first force
/// within 0.1 mm of it), and feels as the coarse lobe does: its force 4 mm in is within 20%
/// of the coarse lobe's mean and of the coarse lobe's force at the same point, at every
/// point, and its mean is within 20% of the coarse lobe's.
///
/// Each lobe at its own reach (the default) does not agree: the patch is then a ring of
/// elements, and a finer mesh is softer under it (printed below).
#[test]
fn proxy_the_fine_lobe_feels_its_surface_too() {
    use springmesh::contact::ProxySettings;
    use springmesh_host_tests::golden::lobe;
    let mut coarse: Lobe<{ springmesh_host_tests::surface::N }, 1024> =
        Lobe::of(Lobe::new().mesh, springmesh_host_tests::haptic::DT);
    let inverse: Vec<f32> = lobe::POSITIONS
        .iter()
        .zip(&lobe::MASSES)
        .map(|(p, m)| if p.z < -0.008 { 0.0 } else { 1.0 / m })
        .collect();
    let baked = springmesh::mesh::BakedMesh {
        inverse_masses: Box::leak(inverse.into_boxed_slice()),
        ..lobe::MESH
    };
    let mesh = baked.mesh().unwrap();
    let mut scratch: Box<springmesh::State<{ lobe::NODES }>> = Box::default();
    scratch.reset(&mesh).unwrap();
    let safe = springmesh::Integrator::safe_step(&springmesh::PositionVerlet, &mesh, &mut scratch)
        .unwrap();
    // The longest step of whole microseconds, at most half the safe step, at which the fine
    // lobe accepts the coarse lobe's coupling (with the damper scaled to the step, as
    // `Lobe::of` scales it).
    let mut accepts = |us: f32| {
        let dt = us * 1e-6;
        let damping = 0.01 * dt / springmesh_host_tests::haptic::DT;
        let ceiling =
            springmesh::stability::max_coupling_stiffness(&mesh, &mut scratch, dt, damping);
        springmesh::stability::COUPLING_SHARE * ceiling >= coarse.settings.stiffness
    };
    let mut us = (0.5 * safe * 1e6).floor();
    while !accepts(us) {
        us -= 1.0;
    }
    let dt = us * 1e-6;
    let mut fine: Lobe<{ lobe::NODES }, 1024> = Lobe::of(mesh, dt);
    fine.settings.stiffness = coarse.settings.stiffness;
    let own: Vec<(f64, f64)> = grid()
        .into_iter()
        .map(|at| (at4(&coarse, at).at4, at4(&fine, at).at4))
        .collect();
    let reach = widest_own_patch(&coarse);
    coarse.proxy = ProxySettings {
        reach,
        ..ProxySettings::DEFAULT
    };
    fine.proxy = coarse.proxy;
    let (patch_c, patch_f) = (patch_at_top(&coarse), patch_at_top(&fine));
    assert!(patch_c < 1024 && patch_f < 1024, "a patch filled the probe");
    let (mut sum_c, mut sum_f, mut lo, mut hi) = (0.0, 0.0, f64::MAX, 0.0f64);
    let mut fines = Vec::new();
    for at in grid() {
        let (c, f) = (at4(&coarse, at), at4(&fine, at));
        assert!(
            f.first.abs() <= 1e-4 && f.at4 > 0.0,
            "at ({:.1}, {:.1}) mm: first force {:.3} mm off, {:.4} N at 4 mm",
            at.0 * 1e3,
            at.1 * 1e3,
            f.first * 1e3,
            f.at4
        );
        sum_c += c.at4;
        sum_f += f.at4;
        lo = lo.min(f.at4 / c.at4);
        hi = hi.max(f.at4 / c.at4);
        fines.push((at, f.at4));
    }
    let n = grid().len() as f64;
    let mean = sum_c / n;
    assert!(
        (sum_f / n / mean - 1.0).abs() <= 0.2,
        "the fine lobe's mean {:.4} N against the coarse lobe's {mean:.4} N",
        sum_f / n
    );
    let (mut below, mut above) = (f64::MAX, 0.0f64);
    for (at, f) in fines {
        below = below.min(f / mean);
        above = above.max(f / mean);
        assert!(
            (f / mean - 1.0).abs() <= 0.2,
            "at ({:.1}, {:.1}) mm: {f:.4} N 4 mm in, the coarse lobe's mean {mean:.4} N",
            at.0 * 1e3,
            at.1 * 1e3
        );
    }
    assert!(
        lo >= 0.8 && hi <= 1.2,
        "the fine lobe's force is {lo:.2} to {hi:.2} of the coarse lobe's at the same point"
    );
    let own_c = own.iter().map(|o| o.0).sum::<f64>() / n;
    let own_f = own.iter().map(|o| o.1).sum::<f64>() / n;
    println!(
        "proxy on the 840-node lobe at {:.0} us (safe step {:.1} us), the coarse lobe's coupling {:.1} N/m: each at its own reach, at 4 mm {own_f:.4} N mean against the coarse lobe's {own_c:.4} N; both at a reach of {:.1} mm ({patch_c} and {patch_f} nodes 4 mm in at the top), {:.4} N against {mean:.4} N, {below:.2} to {above:.2} of the coarse lobe's mean at a grid point ({lo:.2} to {hi:.2} of its force at the same point)",
        dt * 1e6,
        safe * 1e6,
        coarse.settings.stiffness,
        reach * 1e3,
        sum_f / n,
    );
}

/// How many nodes share the reaction 4 mm into the top of `lobe`.
fn patch_at_top<const M: usize, const G: usize>(lobe: &Lobe<M, G>) -> usize {
    let mut probe = lobe.probe();
    let (s, _) = lobe.height(lobe.settled.positions(), (0.0, 0.0)).unwrap();
    for bottom in [s - 1e-6, s - 4e-3] {
        let centre = Vec3::new(0.0, 0.0, (bottom + RADIUS as f64) as f32);
        probe
            .surface_tick(
                &lobe.mesh,
                &lobe.boundary(),
                &lobe.settled,
                Tool::new(centre, RADIUS),
            )
            .unwrap();
    }
    probe.mesh_forces().count()
}

/// A press of `lobe` at `at` from 0.5 mm above its settled surface to 4.5 mm below it.
fn at4<const M: usize, const G: usize>(lobe: &Lobe<M, G>, at: (f64, f64)) -> Pressed {
    let (s, _) = lobe.height(lobe.settled.positions(), at).unwrap();
    pressed(lobe, at, &press(lobe, at, s + 5e-4, s - 4.5e-3, 5e-3), s)
}

/// A slow 6 mm press (5 mm/s) at the top with the proxy: its force-depth curve is within 15%
/// of the static f64 solve of the same mesh under the same contact, from 1 mm to 6 mm
/// (`cargo run --release -p springmesh-host-tests --example proxy_press` draws both).
#[test]
fn proxy_force_depth_follows_the_static_solve() {
    let lobe = Lobe::new();
    let at = (0.0, 0.0);
    let (surface, _) = lobe.height(lobe.settled.positions(), at).unwrap();
    let samples = press(&lobe, at, surface + 5e-4, surface - 6e-3, 5e-3);
    let mut worst = 0.0f64;
    for mm in 1..=6 {
        let depth = mm as f64 * 1e-3;
        let s = samples
            .iter()
            .min_by(|a, b| {
                (a.bottom - (surface - depth))
                    .abs()
                    .total_cmp(&(b.bottom - (surface - depth)).abs())
            })
            .unwrap();
        let reference = static_press(&lobe, at, surface - depth).unwrap();
        let off = (s.force.length() as f64 / reference - 1.0).abs();
        worst = worst.max(off);
        assert!(
            off <= 0.15,
            "{mm} mm: {:.4} N, the static solve {reference:.4} N",
            s.force.length()
        );
    }
    println!(
        "proxy force-depth at the top: within {:.1}% of the static f64 solve from 1 to 6 mm",
        worst * 100.0
    );
}
