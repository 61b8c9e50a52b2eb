//! Real tissue at haptic couplings: the implicit step at 10 and 20 ms with the coupling inside
//! its solve (`contact::coupling`), on the coarse lobe with the volume terms, against the
//! nonlinear f64 equilibrium of the same mesh under the same contact.

use springmesh::{NewtonSettings, NewtonStart, Tool, Vec3};
use springmesh_host_tests::equilibrium::Problem;
use springmesh_host_tests::surface::{Lobe, RADIUS};
use springmesh_host_tests::tissue::{
    frequency_and_decay, lowest_mode, material, model, ring, settle, settled, Press, SETTINGS,
};

/// The device's coupling (N/m), and its damper (N s/m).
const GAIN: (f32, f32) = (2000.0, 0.0);
const GRAVITY: Vec3 = Vec3::new(0.0, 0.0, -9.81);

/// The tool's path at `t` (s) in a 10 s cycle over the lobe's top at `top` (m): down at
/// 5 mm/s to 4 mm, held to 3 s, slid 6 mm each way at 0.25 Hz to 7 s, back to the centre and
/// up by 10 s.
fn path(t: f32, top: f32) -> Tool {
    let c = t % 10.0;
    let depth = if c < 8.0 {
        (0.005 * c).min(0.004)
    } else {
        (0.004 - 0.005 * (c - 8.0)).max(-0.002)
    };
    let x = if (3.0..7.0).contains(&c) {
        0.006 * (core::f32::consts::FRAC_PI_2 * (c - 3.0)).sin()
    } else {
        0.0
    };
    Tool::new(Vec3::new(x, 0.0, top + RADIUS - depth), RADIUS)
}

#[test]
fn stiff_tissue_bounded_at_10_and_20_ms_for_60_s() {
    for e in [3.5e3, 10e3, 30e3, 50e3] {
        for h in [0.01f32, 0.02] {
            let lobe = settled(e, GAIN, h);
            let (top, _) = lobe.height(lobe.settled.positions(), (0.0, 0.0)).unwrap();
            let rest = lobe.settled.energy(&lobe.mesh, &lobe.loads);
            let mut press: Press = Press::new(&lobe, SETTINGS);
            let (mut kinetic, mut force) = (0.0f32, 0.0f32);
            let steps = (60.0 / h).round() as usize;
            for k in 0..steps {
                let f = press.step(path(k as f32 * h, top as f32)).expect("a step");
                assert!(f.is_finite());
                force = force.max(f.length());
                kinetic = kinetic.max(press.state.kinetic_energy(&lobe.mesh));
            }
            // 2 s clear of the lobe: back where it settled, its energy with it.
            for _ in 0..(2.0 / h) as usize {
                press
                    .step(Tool::new(Vec3::new(0.0, 0.0, top as f32 + 0.01), RADIUS))
                    .unwrap();
            }
            let end = press.state.energy(&lobe.mesh, &lobe.loads);
            let drift = press
                .state
                .positions()
                .iter()
                .zip(lobe.settled.positions())
                .map(|(a, b)| (*a - *b).length())
                .fold(0.0f32, f32::max);
            println!(
                "E {e} Pa, h {} ms: largest force {force:.3} N, kinetic energy at most {kinetic:.2e} J; \
                 after: energy {end:.4e} J against {rest:.4e} settled, {:.1} um from it",
                h * 1e3,
                drift * 1e6
            );
            // Under the kinetic energy of the whole lobe at 50 mm/s, five times the tool's
            // fastest.
            let bound = 0.5 * lobe.mesh.total_mass() * 0.05 * 0.05;
            assert!(kinetic < bound, "{kinetic} {bound}");
            assert!(force < 10.0, "{force}");
            assert!(
                drift < 1.0e-5 && (end - rest).abs() <= 1e-3 * rest.abs(),
                "{drift} {end} {rest}"
            );
        }
    }
}

/// A press at the top's centre of `lobe` at 2 mm/s, held at each of `depths` (m) for 2 s: the device
/// force's magnitude (N) at the end of each hold, the f64 equilibrium's force under the coupling of
/// that hold's last step, and the tissue's own force there (the same contact, a coupling of
/// 1e7 N/m: none in series).
fn holds(lobe: &Lobe<139, 24>, depths: &[f32], settings: NewtonSettings) -> Vec<(f64, f64, f64)> {
    let h = lobe.dt;
    let (top, _) = lobe.height(lobe.settled.positions(), (0.0, 0.0)).unwrap();
    let mut press: Press = Press::new(lobe, settings);
    let mut d = 0.0f32;
    let mut out = Vec::new();
    for &depth in depths {
        let mut f = Vec3::ZERO;
        let travel = ((depth - d).abs() / (0.002 * h)).ceil() as usize;
        for _ in 0..travel + (2.0 / h) as usize {
            d = if d < depth {
                (d + 0.002 * h).min(depth)
            } else {
                depth
            };
            f = press
                .step(Tool::new(
                    Vec3::new(0.0, 0.0, top as f32 + RADIUS - d),
                    RADIUS,
                ))
                .unwrap();
        }
        let problem = Problem::new(lobe.mesh, GRAVITY, Some(&press.coupling));
        let reference = problem.push(&problem.solve(press.state.positions()));
        let own = problem.with_stiffness(1e7);
        let tissue = own.push(&own.solve(press.state.positions()));
        // Along the contact's normal, as the equilibrium's push: the normal of the
        // springs-only lobe's top leans 23 degrees at 4 mm.
        out.push((f.length() as f64, reference, tissue));
    }
    out
}

#[test]
fn stiff_tissue_static_force_within_2_percent_of_f64_equilibrium() {
    for e in [3.5e3, 10e3, 30e3, 50e3] {
        let lobe = settled(e, GAIN, 0.01);
        let (force, reference, _) = holds(&lobe, &[0.004], SETTINGS)[0];
        let off = (force / reference - 1.0).abs();
        println!("E {e} Pa, 4 mm in at 10 ms: {force:.4} N, f64 equilibrium {reference:.4} N, {:.2}% off", off * 100.0);
        assert!(off < 0.02, "{force} {reference}");
    }
}

/// The stiffness (N/m) felt and the tissue's own, from holds 0.1 mm either side of 4 mm.
fn felt(lobe: &Lobe<139, 24>) -> (f64, f64) {
    let h = holds(lobe, &[0.0039, 0.0041], SETTINGS);
    ((h[1].0 - h[0].0) / 2e-4, (h[1].2 - h[0].2) / 2e-4)
}

/// Through 2 kN/m the device feels the tissue in series with the coupling,
/// `k K / (k + K)`, and no softer: the coupling is the only compliance the loop adds. On the
/// lobe with the volume terms that is 0.87 of the tissue's own at 3.5 kPa (its 250 N/m at the
/// top), and 0.47 at 30 kPa.
#[test]
fn stiff_tissue_transparency_through_2_kn_per_m() {
    for e in [3.5e3, 30e3] {
        let (felt_k, own) = felt(&settled(e, GAIN, 0.01));
        let k = GAIN.0 as f64;
        let series = k * own / (k + own);
        println!(
            "{} kPa, volume terms (nu 0.45), 4 mm in at the top: felt {felt_k:.1} N/m of the tissue's {own:.1} N/m, {:.3}; in series with {k} N/m: {series:.1} N/m",
            e / 1e3,
            felt_k / own
        );
        assert!((felt_k / series - 1.0).abs() < 0.05, "{felt_k} {series}");
    }
}

/// The lobe's lowest mode rung by the implicit step at 5, 10 and 20 ms against position
/// Verlet at a small safe step: within 10% in frequency at 10 ms on the 3.5 kPa lobe, with
/// the damping the step adds stated (the amplitude left after one period). Backward Euler's
/// own error at `w h` is `atan(w h) / (w h)` in frequency and `1 / sqrt(1 + (w h)^2)` in
/// amplitude a step: at 30 kPa the mode is 3 times faster and 10 ms is past it.
#[test]
fn stiff_tissue_lowest_mode_against_the_explicit_step() {
    for (e, small) in [(3.5e3f32, 5e-5f32), (30e3, 2e-5)] {
        let lobe = settled(e, GAIN, 0.01);
        let (f0, shape) = lowest_mode(&lobe);
        let (fe, de) = frequency_and_decay(&ring(&lobe, &shape, small, None), small, f0);
        println!(
            "{} kPa: lowest mode {f0:.2} Hz (linear, f64); position Verlet at {} us: {fe:.2} Hz, {de:.3} of its amplitude left after a period",
            e / 1e3,
            small * 1e6
        );
        assert!((fe / f0 - 1.0).abs() < 0.1, "{fe} {f0}");
        for h in [0.005f32, 0.01, 0.02] {
            let (fi, di) = frequency_and_decay(&ring(&lobe, &shape, h, Some(SETTINGS)), h, f0);
            println!(
                "  implicit at {} ms: {fi:.2} Hz ({:+.1}% of position Verlet's), {di:.3} left after a period",
                h * 1e3,
                (fi / fe - 1.0) * 100.0
            );
            if e < 1e4 && h == 0.01 {
                assert!((fi / fe - 1.0).abs() < 0.1, "{fi} {fe}");
            }
            assert!(di < de, "the implicit step adds damping: {di} {de}");
        }
    }
}

/// The implicit step's settings against one another (issue 34's table of work, accuracy and
/// added damping): CG products a step (each a 3 x 3 multiply a node and two an edge; the
/// force passes are one a Newton iteration besides), the 3.5 kPa lobe's lowest mode at 10 ms
/// against position Verlet at 50 us and the amplitude it leaves after a period, and the static
/// force 4 mm in through 2 kN/m against the f64 equilibrium at 3.5 and 30 kPa. Every setting
/// of fewer CG products than [`SETTINGS`] misses 10% in frequency. One iteration of 16 from the
/// present state matches it here with a force pass less, but its contact is linearised where
/// the mesh is: with it as `scenarios::stiff::SETTINGS`, `--test multirate` fails its taps,
/// its let-go's port energy and its overrun's.
#[test]
fn stiff_tissue_settings_compared() {
    let soft = settled(3.5e3, GAIN, 0.01);
    let stiff = settled(30e3, GAIN, 0.01);
    let (f0, shape) = lowest_mode(&soft);
    let small = 5e-5f32;
    let (fe, _) = frequency_and_decay(&ring(&soft, &shape, small, None), small, f0);
    let one = NewtonSettings::new(1, 8);
    let rows = [
        ("1 x 8, from the prediction", one),
        (
            "1 x 8, from the present state",
            one.starting_at(NewtonStart::Current),
        ),
        (
            "1 x 16, from the present state",
            NewtonSettings::new(1, 16).starting_at(NewtonStart::Current),
        ),
        ("2 x 4", NewtonSettings::new(2, 4)),
        ("2 x 8 (the stiff scenario's)", SETTINGS),
        ("4 x 32", NewtonSettings::new(4, 32)),
    ];
    println!("| Newton x CG | CG products a step | force passes | lowest mode at 10 ms | left after a period | static force, 3.5 / 30 kPa |");
    println!("|---|---:|---:|---:|---:|---:|");
    let mut met = Vec::new();
    for (name, settings) in rows {
        let (fi, di) = frequency_and_decay(&ring(&soft, &shape, 0.01, Some(settings)), 0.01, f0);
        let mode = fi / fe - 1.0;
        let off: Vec<f64> = [&soft, &stiff]
            .iter()
            .map(|lobe| {
                let (force, reference, _) = holds(lobe, &[0.004], settings)[0];
                force / reference - 1.0
            })
            .collect();
        let products = u32::from(settings.newton_iterations) * u32::from(settings.cg_iterations);
        println!(
            "| {name} | {products} | {} | {:+.1}% | {di:.3} | {:+.3}% / {:+.3}% |",
            settings.newton_iterations,
            mode * 100.0,
            off[0] * 100.0,
            off[1] * 100.0
        );
        let good = mode.abs() < 0.1 && off.iter().all(|o| o.abs() < 0.02);
        met.push((settings, products, good));
    }
    let chosen = met.iter().find(|m| m.0 == SETTINGS).unwrap();
    assert!(chosen.2, "the stiff scenario's settings miss: {chosen:?}");
    for (settings, products, good) in &met {
        if *products < chosen.1 {
            assert!(!good, "{settings:?} does as well for less work");
        }
    }
}

/// The 840-node lobe (held at one end, hanging 50 mm at its tip) with the volume terms at
/// 3.5 kPa, stepped at 10 ms: it settles within 5% of its f64 equilibrium under gravity, and a
/// press 4 mm into its top through 2 kN/m gives the f64 equilibrium's force within 5%.
#[test]
fn stiff_tissue_fine_lobe_at_10_ms() {
    use springmesh_host_tests::golden::lobe as fine;
    type Fine = Press<'static, { fine::NODES }, { fine::SPRINGS }, { fine::TETRAHEDRA }>;
    let m = model::<{ fine::NODES }, { fine::SPRINGS }, { fine::TETRAHEDRA }>(
        &fine::POSITIONS,
        &fine::TETRAHEDRON_TABLE,
        &fine::INVERSE_MASSES,
        &material(3.5e3, Some(0.45)),
    );
    let lobe = Box::leak(Box::new(settle(m, GAIN, 0.01)));
    let rest = lobe.mesh.rest_positions();
    let gravity = Problem::new::<1>(lobe.mesh, GRAVITY, None);
    let reference = gravity.solve(lobe.settled.positions());
    let sag = |x: &[[f64; 3]]| {
        x.iter()
            .zip(rest)
            .map(|(a, r)| {
                ((a[0] - r.x as f64).powi(2)
                    + (a[1] - r.y as f64).powi(2)
                    + (a[2] - r.z as f64).powi(2))
                .sqrt()
            })
            .fold(0.0, f64::max)
    };
    let settled: Vec<[f64; 3]> = lobe
        .settled
        .positions()
        .iter()
        .map(|p| [p.x as f64, p.y as f64, p.z as f64])
        .collect();
    let (stepped, exact) = (sag(&settled), sag(&reference));
    println!("840 nodes, 3.5 kPa, volume terms: largest sag {:.2} mm stepped at 10 ms, {:.2} mm at equilibrium", stepped * 1e3, exact * 1e3);
    assert!((stepped / exact - 1.0).abs() < 0.05, "{stepped} {exact}");
    let n = rest.len() as f32;
    let (cx, cy) = (
        rest.iter().map(|p| p.x).sum::<f32>() / n,
        rest.iter().map(|p| p.y).sum::<f32>() / n,
    );
    let (top, _) = lobe
        .height(lobe.settled.positions(), (cx as f64, cy as f64))
        .unwrap();
    let mut press: Fine = Press::new(lobe, SETTINGS);
    let mut f = Vec3::ZERO;
    for k in 0..400 {
        let d = (0.002 * k as f32 * 0.01).min(0.004);
        f = press
            .step(Tool::new(
                Vec3::new(cx, cy, top as f32 + RADIUS - d),
                RADIUS,
            ))
            .unwrap();
    }
    let p = Problem::new(lobe.mesh, GRAVITY, Some(&press.coupling));
    let reference = p.push(&p.solve(press.state.positions()));
    println!(
        "  4 mm in at the top: {:.4} N, f64 equilibrium {reference:.4} N",
        f.length()
    );
    assert!((f.length() as f64 / reference - 1.0).abs() < 0.05);
}

/// Pressed from below where the lobe is held (its underside, every node of the patch pinned),
/// the device feels the coupling itself: a wall of 2 kN/m, where the explicit step's 60.8
/// N/m ceiling made it a sponge.
#[test]
fn stiff_tissue_held_underside_is_a_wall() {
    let lobe = settled(3.5e3, GAIN, 0.01);
    let bottom = lobe.underside();
    let mut press: Press = Press::new(&lobe, SETTINGS);
    let mut force = |depth: f32| {
        let mut f = Vec3::ZERO;
        for _ in 0..50 {
            f = press
                .step(Tool::new(
                    Vec3::new(0.0, 0.0, bottom - RADIUS + depth),
                    RADIUS,
                ))
                .unwrap();
        }
        f
    };
    let _ = force(0.0005);
    let (a, b) = (force(0.0009), force(0.0011));
    let pinned = press
        .coupling
        .shares()
        .iter()
        .all(|s| lobe.mesh.inverse_masses()[s.node as usize] == 0.0);
    let felt = (a.length() - b.length()).abs() as f64 / 2e-4;
    println!("the held underside, 1 mm in: {:.4} N down, felt {felt:.0} N/m, every patch node pinned: {pinned}", b.length());
    assert!(pinned && b.z < 0.0);
    assert!(felt >= 1800.0, "{felt}");
}

/// The device's force limit inside the solve: pressed 4 mm into the 30 kPa lobe (4 N through
/// 2 kN/m) with a 3 N limit, the device never gets more than 3 N, and the mesh got the same
/// force, the step having solved with it.
#[test]
fn stiff_tissue_force_limit_inside_the_solve() {
    let mut lobe = settled(30e3, GAIN, 0.01);
    lobe.settings.max_force = 3.0;
    let (top, _) = lobe.height(lobe.settled.positions(), (0.0, 0.0)).unwrap();
    let mut press: Press = Press::new(&lobe, SETTINGS);
    let mut largest = 0.0f32;
    let mut f = Vec3::ZERO;
    for k in 0..300 {
        let d = (0.005 * k as f32 * 0.01).min(0.004);
        f = press
            .step(Tool::new(
                Vec3::new(0.0, 0.0, top as f32 + RADIUS - d),
                RADIUS,
            ))
            .unwrap();
        largest = largest.max(f.length());
    }
    println!(
        "30 kPa, 4 mm in through 2 kN/m, limit 3 N: at most {largest:.4} N, held at {:.4} N",
        f.length()
    );
    assert!(largest <= 3.0 && f.length() > 2.99, "{largest} {f:?}");
}

/// One Newton iteration a step against the 2 kN/m coupling, held 4 mm in at the top of the
/// 3.5 kPa lobe: from the present state (Baraff and Witkin's step) it holds the force of
/// [`SETTINGS`]' two; from the prediction it lets go wherever the prediction lifts off and
/// comes back deep the step after, ringing from step to step.
#[test]
fn stiff_tissue_one_newton_iteration_from_the_present_state() {
    let lobe = settled(3.5e3, GAIN, 0.01);
    let (top, _) = lobe.height(lobe.settled.positions(), (0.0, 0.0)).unwrap();
    let hold = |settings: NewtonSettings| -> (f32, f32) {
        let mut press: Press = Press::new(&lobe, settings);
        let mut d = 0.0f32;
        let (mut low, mut high) = (f32::MAX, 0.0f32);
        for k in 0..400 {
            d = (d + 0.002 * lobe.dt).min(0.004);
            let tool = Tool::new(Vec3::new(0.0, 0.0, top as f32 + RADIUS - d), RADIUS);
            let f = press.step(tool).unwrap().length();
            if k >= 300 {
                (low, high) = (low.min(f), high.max(f));
            }
        }
        (low, high)
    };
    let (two, _) = hold(SETTINGS);
    let one = NewtonSettings::new(1, 8);
    let (low, high) = hold(one.starting_at(NewtonStart::Current));
    let (p_low, p_high) = hold(one);
    println!(
        "held 4 mm in, the last second: 2 Newton x 8 CG {two:.4} N; 1 x 8 from the present state {low:.4} to {high:.4} N; from the prediction {p_low:.4} to {p_high:.4} N"
    );
    assert!((low / two - 1.0).abs() < 0.01 && (high / two - 1.0).abs() < 0.01);
    assert!(p_high > 2.0 * p_low, "{p_low} {p_high}");
}
