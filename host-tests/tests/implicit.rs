//! Implicit Euler: Newton-Raphson with matrix-free CG.

use springmesh::{
    Error, ImplicitEuler, Material, Model, NewtonSettings, NewtonStart, Param, PositionVerlet,
    Termination, Vec3,
};
use springmesh_host_tests::{pinned_block, settle, snapshot, static_solve, verlet_limit};

fn settings(newton: u16, cg: u16, termination: Termination) -> NewtonSettings {
    NewtonSettings {
        newton_iterations: newton,
        cg_iterations: cg,
        tolerance: 1.0e-7,
        termination,
        start: NewtonStart::Prediction,
    }
}

#[test]
fn implicit_stable_at_50_times_the_verlet_limit_and_matches_verlet_statics() {
    let push = Vec3::new(0.0, -1.0e-3, 0.0);
    let (mut block, tip) = pinned_block(&Material::LIVER, 0.005);
    block.set_force(tip, push).unwrap();
    let safe = block.safe_step(&PositionVerlet).unwrap();
    let limit = verlet_limit(&*block, safe, 8.0 * safe);
    let h = 50.0 * limit;
    println!(
        "Verlet limit {:.3} ms, implicit step {:.1} ms",
        limit * 1e3,
        h * 1e3
    );

    let mut implicit = block.clone();
    let mut ie: Box<ImplicitEuler<125>> =
        Box::new(ImplicitEuler::with_settings(settings(4, 200, Termination::FixedWork)).unwrap());
    // Energy relative to the start, at rest: a constant load can only lower it (the elastic
    // and kinetic energy it puts in are paid for by its potential), and damping, physical or
    // numerical, lowers it further.
    let e0 = implicit.energy();
    let mut highest = f32::NEG_INFINITY;
    for _ in 0..40 {
        implicit.step(&mut *ie, h).unwrap();
        assert!(implicit.positions().iter().all(|p| p.is_finite()));
        highest = highest.max(implicit.energy() - e0);
    }
    let u_implicit = implicit.displacement(tip);
    let work = push.length() * u_implicit;
    assert!(
        highest <= 1.0e-3 * work,
        "energy rose by {highest} (work scale {work})"
    );
    // Settled: elastic energy F u / 2, load potential -F u, so E - E0 = -F u / 2.
    let de = implicit.energy() - e0;
    assert!(
        (de + 0.5 * work).abs() <= 0.02 * work,
        "E - E0 = {de}, -Fu/2 = {}",
        -0.5 * work
    );

    let mut verlet = block.clone();
    settle(
        &mut *verlet,
        &mut PositionVerlet,
        0.9 * safe,
        1.0e-8,
        400_000,
    );
    let u_verlet = verlet.displacement(tip);
    let u_linear = static_solve(&*block)[tip as usize]
        .iter()
        .map(|c| c * c)
        .sum::<f64>()
        .sqrt() as f32;
    println!(
        "static displacement: implicit {:.5} mm, Verlet {:.5} mm, linear solve {:.5} mm",
        u_implicit * 1e3,
        u_verlet * 1e3,
        u_linear * 1e3
    );
    assert!((u_implicit - u_verlet).abs() <= 0.01 * u_verlet);
    assert!((u_implicit - u_linear).abs() <= 0.02 * u_linear);
}

#[test]
fn implicit_newton_residual_below_tolerance_within_caps_at_a_normal_step() {
    let (mut block, tip) = pinned_block(&Material::LIVER, 0.005);
    block.set_force(tip, Vec3::new(0.0, -2.0e-3, 0.0)).unwrap();
    block.set_gravity(Vec3::new(0.0, -9.81, 0.0)).unwrap();
    let tol = 1.0e-7;
    let mut ie: Box<ImplicitEuler<125>> =
        Box::new(ImplicitEuler::with_settings(settings(8, 200, Termination::Tolerance)).unwrap());
    for _ in 0..50 {
        let r = block.step(&mut *ie, 1.0e-3).unwrap();
        assert!(
            r.residual <= tol,
            "residual {} after {} Newton",
            r.residual,
            r.newton_iterations
        );
        assert!(r.newton_iterations <= 8 && r.cg_iterations <= 8 * 200);
    }
    // The caps bind: on a fresh load at a long step, one Newton iteration of two CG
    // iterations does not reach the tolerance, and the report says so.
    let (mut fresh, tip) = pinned_block(&Material::LIVER, 0.005);
    fresh.set_force(tip, Vec3::new(0.0, -2.0e-3, 0.0)).unwrap();
    let mut short: Box<ImplicitEuler<125>> =
        Box::new(ImplicitEuler::with_settings(settings(1, 2, Termination::Tolerance)).unwrap());
    let r = fresh.step(&mut *short, 2.0e-2).unwrap();
    assert!(r.residual > tol, "residual {}", r.residual);
}

#[test]
fn implicit_cg_alone_solves_a_system_with_known_solution() {
    // A chain along x: node 0 pinned, 1 and 2 free, springs k at rest. At rest K = k n n^T,
    // so J = M + h^2 K couples x only: for u = (u1, u2) along x,
    // (J u)_1 = m u1 + h^2 k (2 u1 - u2), (J u)_2 = m u2 + h^2 k (u2 - u1); along y, J = M.
    let (m, k, h) = (0.5f32, 200.0f32, 0.05f32);
    let mut model: Model<3, 2> = Model::new();
    for i in 0..3 {
        model
            .add_node(Vec3::new(0.1 * i as f32, 0.0, 0.0), m)
            .unwrap();
    }
    model.add_spring(0, 1, k, 0.0).unwrap();
    model.add_spring(1, 2, k, 0.0).unwrap();
    model.pin(0).unwrap();
    let (u1, u2, w1, w2) = (0.01f32, 0.03f32, -0.02f32, 0.005f32);
    let hk = h * h * k;
    let b = [
        Vec3::new(5.0, 5.0, 5.0), // pinned row: ignored
        Vec3::new(m * u1 + hk * (2.0 * u1 - u2), m * w1, 0.0),
        Vec3::new(m * u2 + hk * (u2 - u1), m * w2, 0.0),
    ];
    let mut ie =
        ImplicitEuler::<3>::with_settings(settings(1, 10, Termination::Tolerance)).unwrap();
    let (u, iterations) = ie.solve_linear(&model.mesh(), model.state(), h, &b, 1.0e-9);
    let want = [Vec3::ZERO, Vec3::new(u1, w1, 0.0), Vec3::new(u2, w2, 0.0)];
    for (got, want) in u.iter().zip(want) {
        assert!((*got - want).length() < 1.0e-6, "{got:?} against {want:?}");
    }
    // CG converges in at most as many iterations as there are unknowns (6 free).
    assert!(iterations <= 6, "{iterations} iterations");
}

#[test]
fn implicit_fixed_work_runs_exactly_the_caps_whatever_the_state() {
    let (mut block, tip) = pinned_block(&Material::LIVER, 0.005);
    let mut ie: Box<ImplicitEuler<125>> =
        Box::new(ImplicitEuler::with_settings(settings(3, 17, Termination::FixedWork)).unwrap());
    let mut counts = Vec::new();
    // At rest (residual 0), under load, and thrown about.
    counts.push(block.step(&mut *ie, 2.0e-3).unwrap());
    block.set_force(tip, Vec3::new(0.0, -5.0e-3, 0.0)).unwrap();
    counts.push(block.step(&mut *ie, 2.0e-3).unwrap());
    for i in 0..block.node_count() as u16 {
        let _ = block.set_velocity(i, Vec3::new((i as f32).sin(), 0.3, -0.2));
    }
    counts.push(block.step(&mut *ie, 2.0e-2).unwrap());
    for r in &counts {
        assert_eq!((r.newton_iterations, r.cg_iterations), (3, 3 * 17), "{r:?}");
    }
    // The first step started at rest: its residual is exactly zero and stays finite.
    assert_eq!(counts[0].residual, 0.0);
    // With the tolerance mode, the step at rest does no work at all.
    let (mut rest, _) = pinned_block(&Material::LIVER, 0.005);
    let mut lazy =
        ImplicitEuler::<125>::with_settings(settings(3, 17, Termination::Tolerance)).unwrap();
    let r = rest.step(&mut lazy, 2.0e-3).unwrap();
    assert_eq!((r.newton_iterations, r.cg_iterations), (0, 0));
}

#[test]
fn implicit_pinned_nodes_stay_put() {
    let (mut block, tip) = pinned_block(&Material::LIVER, 0.005);
    block.set_force(tip, Vec3::new(0.0, -5.0e-3, 0.0)).unwrap();
    let mut ie: Box<ImplicitEuler<125>> =
        Box::new(ImplicitEuler::with_settings(NewtonSettings::default()).unwrap());
    for _ in 0..20 {
        block.step(&mut *ie, 0.05).unwrap();
    }
    for (i, (p, r)) in block
        .positions()
        .iter()
        .zip(block.rest_positions())
        .enumerate()
    {
        if block.is_pinned(i as u16) {
            assert_eq!(p, r);
        }
    }
    assert!(block.displacement(tip) > 1.0e-5);
}

#[test]
fn implicit_bad_settings_are_refused() {
    let bad = [
        (
            settings(0, 10, Termination::FixedWork),
            Error::OutOfRange(Param::Iterations),
        ),
        (
            settings(65, 10, Termination::FixedWork),
            Error::OutOfRange(Param::Iterations),
        ),
        (
            settings(2, 0, Termination::FixedWork),
            Error::OutOfRange(Param::Iterations),
        ),
        (
            settings(2, 4097, Termination::FixedWork),
            Error::OutOfRange(Param::Iterations),
        ),
        (
            NewtonSettings {
                tolerance: 0.0,
                ..NewtonSettings::default()
            },
            Error::NonPositive(Param::Tolerance),
        ),
        (
            NewtonSettings {
                tolerance: f32::NAN,
                ..NewtonSettings::default()
            },
            Error::NonFinite(Param::Tolerance),
        ),
    ];
    let mut ie = ImplicitEuler::<4>::with_settings(NewtonSettings::default()).unwrap();
    for (s, want) in bad {
        assert_eq!(ImplicitEuler::<4>::with_settings(s).err(), Some(want));
        assert_eq!(ie.set_settings(s), Err(want));
        assert_eq!(ie.settings(), NewtonSettings::default());
    }
    // A bad step size leaves the model as it was.
    let (mut block, _) = pinned_block(&Material::LIVER, 0.005);
    let mut ie: Box<ImplicitEuler<125>> =
        Box::new(ImplicitEuler::with_settings(NewtonSettings::default()).unwrap());
    let before = snapshot(&*block);
    assert_eq!(
        block.step(&mut *ie, -1.0),
        Err(Error::NonPositive(Param::TimeStep))
    );
    assert_eq!(snapshot(&*block), before);
}
