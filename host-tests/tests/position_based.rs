//! Position-based integrators: the seed's PBD and XPBD.

use springmesh::mesh::{Split, SpringParams, SquareMesh, TetBox};
use springmesh::tetrahedron::signed_volume;
use springmesh::{
    Error, ImplicitEuler, Integrator, Material, Model, NewtonSettings, NewtonStart, Param, Pbd,
    PbdSettings, PositionVerlet, Termination, Vec3, Xpbd,
};
use springmesh_host_tests::snapshot;

const SHEET: SquareMesh = SquareMesh::uniform(
    11,
    4,
    0.01,
    0.02,
    SpringParams {
        stiffness: 20.0,
        damping: 0.02,
    },
);
type Sheet = Model<{ SHEET.node_count() }, { SHEET.spring_count() }>;

fn sheet() -> Box<Sheet> {
    sheet_of(SHEET)
}

fn sheet_of(mesh: SquareMesh) -> Box<Sheet> {
    let mut m: Box<Sheet> = Box::new(Model::new());
    mesh.build(&mut *m.edit()).unwrap();
    SHEET.pin_left_edge(&mut *m.edit()).unwrap();
    m.set_gravity(Vec3::new(0.0, -9.81, 0.0)).unwrap();
    m
}

/// A stiffer sheet (it sags about 4 cm), lightly damped.
const STIFF: SquareMesh = SquareMesh::uniform(
    11,
    4,
    0.01,
    0.02,
    SpringParams {
        stiffness: 100.0,
        damping: 0.1,
    },
);

/// Static sag (m) of the stiff sheet's free right corner under `integ`: 6 s of simulated
/// time with kinetic damping (every velocity zeroed when the kinetic energy passes a peak),
/// which settles the lightly damped first mode without changing where the method comes to
/// rest: the fixed point of its own step.
fn sag(integ: &mut dyn Integrator<{ SHEET.node_count() }>, dt: f32) -> f32 {
    let mut m = sheet_of(STIFF);
    let mut ke_prev = 0.0;
    for _ in 0..(6.0 / dt) as usize {
        m.step(integ, dt).unwrap();
        let ke = m.kinetic_energy();
        if ke < ke_prev {
            for i in 0..m.node_count() as u16 {
                m.set_velocity(i, Vec3::ZERO).unwrap();
            }
        }
        ke_prev = if ke < ke_prev { 0.0 } else { ke };
    }
    let tip = SHEET.node(SHEET.columns - 1, 0).unwrap() as usize;
    m.rest_positions()[tip].y - m.positions()[tip].y
}

fn change(a: f32, b: f32) -> f32 {
    (a - b).abs() / b.abs()
}

#[test]
fn xpbd_sag_does_not_depend_on_iterations_or_step_and_pbd_does() {
    type X = Xpbd<{ SHEET.node_count() }, { SHEET.spring_count() }>;
    let xpbd = |it: u16, dt: f32| sag(&mut *Box::new(X::with_iterations(it).unwrap()), dt);
    let (x10, x40, x10_half) = (xpbd(10, 2.0e-3), xpbd(40, 2.0e-3), xpbd(10, 1.0e-3));
    let pbd = |it: u16, dt: f32| {
        // Slack 0: the seed's stretch and compress bounds hold every spring at its rest
        // length, so the sheet's give comes from how far Gauss-Seidel gets.
        let s = PbdSettings {
            iterations: it,
            stretch: 0.0,
            compress: 0.0,
            min_volume: 0.2,
        };
        sag(
            &mut *Box::new(Pbd::<{ SHEET.node_count() }>::with_settings(s).unwrap()),
            dt,
        )
    };
    let (p10, p40, p10_half) = (pbd(10, 2.0e-3), pbd(40, 2.0e-3), pbd(10, 1.0e-3));
    let settings = NewtonSettings {
        newton_iterations: 20,
        cg_iterations: 400,
        tolerance: 1.0e-9,
        termination: Termination::Tolerance,
        start: NewtonStart::Prediction,
    };
    let reference = sag(
        &mut *Box::new(ImplicitEuler::with_settings(settings).unwrap()),
        0.05,
    );
    println!("sag (mm): XPBD 10 it {:.3}, 40 it {:.3}, dt/2 {:.3}; PBD 10 it {:.3}, 40 it {:.3}, dt/2 {:.3}; implicit Euler {:.3}",
        x10 * 1e3, x40 * 1e3, x10_half * 1e3, p10 * 1e3, p40 * 1e3, p10_half * 1e3, reference * 1e3);
    assert!(
        change(x10, x40) < 0.02,
        "XPBD iterations: {x10} against {x40}"
    );
    assert!(
        change(x10, x10_half) < 0.02,
        "XPBD step: {x10} against {x10_half}"
    );
    // The contrast: plain PBD moves by more, both ways.
    assert!(change(p10, p40) > change(x10, x40) && change(p10, p40) > 0.02);
    assert!(change(p10, p10_half) > change(x10, x10_half) && change(p10, p10_half) > 0.02);
    // And converged XPBD is the same sheet as the mass-spring model itself.
    assert!(
        change(x40, reference) < 0.02,
        "XPBD {x40} against {reference}"
    );
}

/// A sheet stiff enough that gravity is a modest load: its springs strain by up to 2.1% when
/// free.
const MODEST: SquareMesh = SquareMesh::uniform(
    11,
    4,
    0.01,
    0.02,
    SpringParams {
        stiffness: 1000.0,
        damping: 1.0,
    },
);

/// Extreme spring strains (1) of `m`.
fn strains(m: &Sheet) -> (f32, f32) {
    m.springs()
        .iter()
        .map(|s| {
            let l = (m.positions()[s.j() as usize] - m.positions()[s.i() as usize]).length();
            l / s.rest_length() - 1.0
        })
        .fold((0.0f32, 0.0f32), |(lo, hi), e| (lo.min(e), hi.max(e)))
}

/// Largest violation (1, in strain) of the bounds `+-slack` over 3 s of PBD.
fn pbd_violation(slack: f32, iterations: u16) -> f32 {
    let settings = PbdSettings {
        iterations,
        stretch: slack,
        compress: slack,
        min_volume: 0.2,
    };
    let mut pbd: Box<Pbd<{ SHEET.node_count() }>> = Box::new(Pbd::with_settings(settings).unwrap());
    let mut m = sheet_of(MODEST);
    let mut worst = 0.0f32;
    for _ in 0..3000 {
        m.step(&mut *pbd, 1.0e-3).unwrap();
        let (lo, hi) = strains(&m);
        worst = worst.max(-slack - lo).max(hi - slack);
    }
    worst
}

#[test]
fn pbd_keeps_stretch_and_compress_within_bounds_under_a_modest_load() {
    let slack = 0.01;
    let (v40, v100) = (pbd_violation(slack, 40), pbd_violation(slack, 100));
    println!("largest violation past a 1% bound: {v40:.5} at 40 sweeps, {v100:.5} at 100");
    // Gauss-Seidel sweeps leave a residual that shrinks as they are added: at 100 sweeps it is
    // within 3% of the slack (2.6% seen since the step carries its displacement exactly,
    // 1.9% before: the worst of 3000 steps moves with the round-off).
    assert!(v100 <= 0.03 * slack, "violation {v100}");
    assert!(v100 < v40);
    // Not vacuous: without the constraints the same load strains springs past the bounds.
    let mut free = sheet_of(MODEST);
    for _ in 0..60_000 {
        free.step(&mut PositionVerlet, 5.0e-5).unwrap();
    }
    let (lo, hi) = strains(&free);
    println!("free strains {lo:.5} .. {hi:.5}");
    assert!(lo < -slack && hi > slack);
}

#[test]
fn pbd_no_tetrahedron_inverts_when_a_node_is_pushed_through_its_neighbours() {
    let b = TetBox::new([4, 4, 2], 0.005, Split::Six);
    type M = Model<75, 400, 192>;
    let build = || {
        let mut m: Box<M> = Box::new(Model::new());
        b.build(&Material::LIVER, &mut *m.edit()).unwrap();
        for j in 0..5 {
            for k in 0..3 {
                m.pin(b.node_at(0, j, k).unwrap()).unwrap();
            }
        }
        m
    };
    let grabbed = b.node_at(2, 2, 2).unwrap();
    let start = Vec3::new(0.01, 0.01, 0.01);
    let min_volume = |m: &M| {
        m.tetrahedra()
            .iter()
            .map(|t| signed_volume(t.nodes().map(|i| m.positions()[i as usize])) / t.rest_volume())
            .fold(f32::INFINITY, f32::min)
    };
    let push = |m: &mut M, k: usize| {
        // Grasp the top-centre node and drive it 1.6 cells down, through the layer below.
        let depth = 0.008 * (k as f32 / 200.0).min(1.0);
        m.set_position(grabbed, start - Vec3::new(0.0, 0.0, depth))
            .unwrap();
    };
    let mut m = build();
    m.pin(grabbed).unwrap();
    let mut pbd: Box<Pbd<75>> = Box::new(Pbd::with_settings(PbdSettings::default()).unwrap());
    let mut lowest = f32::INFINITY;
    for k in 0..400 {
        push(&mut m, k);
        m.step(&mut *pbd, 1.0e-3).unwrap();
        lowest = lowest.min(min_volume(&m));
        assert!(lowest > 0.0, "a tetrahedron inverted at step {k}");
    }
    println!("PBD: smallest volume fraction {lowest:.3}");
    // Not vacuous: the same push under Verlet, with no direction constraint, inverts one.
    let mut v = build();
    v.pin(grabbed).unwrap();
    let mut verlet_lowest = f32::INFINITY;
    for k in 0..400 {
        push(&mut v, k);
        v.step(&mut PositionVerlet, 1.0e-3).unwrap();
        verlet_lowest = verlet_lowest.min(min_volume(&v));
    }
    println!("Verlet: smallest volume fraction {verlet_lowest:.3}");
    assert!(verlet_lowest < 0.0);
}

#[test]
fn pbd_and_xpbd_bad_settings_are_refused() {
    let bad =
        |s: PbdSettings, want: Error| assert_eq!(Pbd::<4>::with_settings(s).err(), Some(want));
    let d = PbdSettings::default();
    bad(
        PbdSettings { iterations: 0, ..d },
        Error::OutOfRange(Param::Iterations),
    );
    bad(
        PbdSettings {
            iterations: 257,
            ..d
        },
        Error::OutOfRange(Param::Iterations),
    );
    bad(
        PbdSettings { stretch: -0.1, ..d },
        Error::Negative(Param::Compliance),
    );
    bad(
        PbdSettings { compress: 1.0, ..d },
        Error::OutOfRange(Param::Compliance),
    );
    bad(
        PbdSettings {
            min_volume: f32::NAN,
            ..d
        },
        Error::NonFinite(Param::Compliance),
    );
    assert_eq!(
        Xpbd::<4, 4>::with_iterations(0).err(),
        Some(Error::OutOfRange(Param::Iterations))
    );
    assert_eq!(
        Xpbd::<4, 4>::with_iterations(300).err(),
        Some(Error::OutOfRange(Param::Iterations))
    );
    // A bad step leaves the model as it was, for both.
    let mut m = sheet();
    let before = snapshot(&*m);
    let mut p: Box<Pbd<{ SHEET.node_count() }>> = Box::new(Pbd::with_settings(d).unwrap());
    let mut x: Box<Xpbd<{ SHEET.node_count() }, { SHEET.spring_count() }>> =
        Box::new(Xpbd::with_iterations(10).unwrap());
    assert_eq!(
        m.step(&mut *p, 0.0),
        Err(Error::NonPositive(Param::TimeStep))
    );
    assert_eq!(
        m.step(&mut *x, f32::NAN),
        Err(Error::NonFinite(Param::TimeStep))
    );
    assert_eq!(snapshot(&*m), before);
}

#[test]
fn pbd_and_xpbd_hold_pinned_nodes_and_conserve_free_momentum() {
    let mut m = sheet();
    let mut x: Box<Xpbd<{ SHEET.node_count() }, { SHEET.spring_count() }>> =
        Box::new(Xpbd::with_iterations(10).unwrap());
    for _ in 0..500 {
        m.step(&mut *x, 2.0e-3).unwrap();
    }
    for r in 0..SHEET.rows {
        let i = SHEET.node(0, r).unwrap() as usize;
        assert_eq!(m.positions()[i], m.rest_positions()[i]);
    }
    // Free sheet, no loads, a spin: XPBD's pairwise moves weighted by inverse mass keep the
    // centre of mass moving uniformly.
    let mut free: Box<Sheet> = Box::new(Model::new());
    SHEET.build(&mut *free.edit()).unwrap();
    for i in 0..free.node_count() as u16 {
        let p = free.positions()[i as usize];
        free.set_velocity(
            i,
            Vec3::new(-p.y, p.x, 0.0) * 5.0 + Vec3::new(0.1, 0.0, 0.0),
        )
        .unwrap();
    }
    let p0 = free.momentum();
    let (dt, steps) = (2.0e-3f32, 500);
    for _ in 0..steps {
        free.step(&mut *x, dt).unwrap();
    }
    // Velocities are differences of positions, each rounded to an ulp of |x|: at most
    // eps sum m |x| / dt of momentum round-off per step.
    let moment: f32 = free
        .positions()
        .iter()
        .zip(free.masses())
        .map(|(x, m)| x.length() * m)
        .sum();
    let bound = steps as f32 * f32::EPSILON * moment / dt;
    let drift = (free.momentum() - p0).length();
    assert!(drift < bound, "drift {drift}, bound {bound}");
}
