//! Refined spring lengths (`springmesh::lengths`): the forces of the exact mode to 1e-5 of the
//! largest force, on the liver lattices with a probe pushing at 0.5 m/s at the 1 kHz step, and
//! safe where a kept length is stale or a spring collapses.

use springmesh::integrate::{Explicit, Refined};
use springmesh::mesh::Split;
use springmesh::{Error, Integrator, Model, PositionVerlet, SemiImplicitEuler, Tool, Vec3};
use springmesh_host_tests::forces::forces_f64;
use springmesh_host_tests::lattice;

/// The lattice of `split` (`springmesh_host_tests::lattice`), and the middle of its top face
/// (m), where the probe presses.
fn lattice(split: Split) -> (Box<Model<112, 700, 324>>, Vec3) {
    (lattice::lattice(split).0, Vec3::new(0.03, 0.015, 0.03))
}

fn distance(a: Vec3, b: [f64; 3]) -> f64 {
    let d = [a.x as f64 - b[0], a.y as f64 - b[1], a.z as f64 - b[2]];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// What a run of the refined mode beside the exact one found.
#[derive(Debug, Default)]
struct Comparison {
    /// The largest refined-minus-exact force difference (N) over nodes and steps.
    difference: f64,
    /// The largest exact net force (N) over nodes and steps.
    force: f64,
    /// The worst per-step error against f64, as a fraction of that step's largest force:
    /// of the exact mode and of the refined one.
    exact_vs_f64: f64,
    refined_vs_f64: f64,
    /// The largest spring strain reached.
    strain: f64,
    /// The largest change of a spring's length in one step, as a fraction of the length.
    change: f64,
}

/// Runs `integrator` refined on a liver lattice at step `dt` (s) while a probe pushes into
/// its top at 0.5 m/s, and at every step evaluates the exact mode (a step of a copy of the
/// state) and f64 at the same positions.
fn compare<I>(split: Split, integrator: I, drift_first: bool, dt: f32) -> Comparison
where
    I: Explicit<112> + Clone,
{
    let (mut m, top) = lattice(split);
    let mut refined: Refined<I, 700> = Refined::new(integrator.clone());
    let mut exact = integrator;
    let settings = lattice::probe_settings(&mut m, dt);
    let mut probe: springmesh::Probe<16> = m.new_probe(settings).unwrap();
    let radius = 0.004;
    let mut out = Comparison::default();
    let lengths = |m: &Model<112, 700, 324>| -> Vec<f32> {
        let x = m.positions();
        m.mesh()
            .springs()
            .iter()
            .map(|s| (x[s.j() as usize] - x[s.i() as usize]).length())
            .collect()
    };
    let mut last = lengths(&m);
    // In at 0.5 m/s to 8 mm deep and out again, five times: 0.32 s.
    let steps = (0.32 / dt) as usize;
    for n in 0..steps {
        let t = n as f32 * dt;
        let phase = (t / 0.032) % 1.0;
        let depth = 0.5 * 0.032 * if phase < 0.5 { phase } else { 1.0 - phase };
        let tool = Tool {
            position: top + Vec3::new(0.0, 0.0, radius - depth),
            radius,
        };
        probe.tick(&m.mesh(), m.state(), tool).unwrap();
        let mesh = m.mesh();
        // Where the step evaluates its forces: position Verlet at the half-step drift.
        let h = if drift_first { 0.5 * dt } else { 0.0 };
        let x: Vec<Vec3> = m
            .positions()
            .iter()
            .zip(m.velocities())
            .map(|(x, v)| if drift_first { *x + *v * h } else { *x })
            .collect();
        let reference = forces_f64(&mesh, &x, m.velocities(), &(m.loads(), &probe));
        let mut other = m.state().clone();
        exact
            .step(&mesh, &(m.loads(), &probe), &mut other, dt)
            .unwrap();
        m.step_with(&mut refined, &probe, dt).unwrap();
        let (fe, fr) = (other.forces(), m.state().forces());
        let scale = fe.iter().map(|f| f.length()).fold(0.0, f32::max) as f64;
        let worst = |f: &[Vec3]| {
            f.iter()
                .zip(&reference)
                .map(|(a, b)| distance(*a, *b))
                .fold(0.0, f64::max)
        };
        out.exact_vs_f64 = out.exact_vs_f64.max(worst(fe) / scale);
        out.refined_vs_f64 = out.refined_vs_f64.max(worst(fr) / scale);
        out.force = out.force.max(scale);
        for (a, b) in fr.iter().zip(fe) {
            out.difference = out.difference.max((*a - *b).length() as f64);
        }
        let now = lengths(&m);
        for ((s, l), l0) in m.mesh().springs().iter().zip(&now).zip(&last) {
            let rest = s.rest_length();
            out.strain = out.strain.max(((l - rest) / rest).abs() as f64);
            out.change = out.change.max(((l - l0) / l0).abs() as f64);
        }
        last = now;
    }
    out
}

#[test]
fn refined_forces_are_the_exact_ones_within_1e_5_under_a_fast_probe() {
    let dt = 1.0e-3;
    for (split, name) in [(Split::Six, "six"), (Split::Five, "five")] {
        for (c, integrator) in [
            (compare(split, PositionVerlet, true, dt), "position Verlet"),
            (
                compare(split, SemiImplicitEuler, false, dt),
                "semi-implicit Euler",
            ),
        ] {
            println!(
                "refined {name}-split {integrator}: largest force difference {:.2e} N, {:.2e} of \
                 the largest force {:.3} N; against f64, per step, exact {:.2e}, refined {:.2e}; \
                 strain up to {:.0}%, length change in a step up to {:.2e}",
                c.difference,
                c.difference / c.force,
                c.force,
                c.exact_vs_f64,
                c.refined_vs_f64,
                100.0 * c.strain,
                c.change
            );
            assert!(
                c.difference <= 1.0e-5 * c.force,
                "{name} {integrator}: {c:?}"
            );
            // Per step, at rest too (the forces then are the weights, about 0.01 N, and one
            // ulp of a 1 cm spring's length is k 9.3e-10 m): within a few times the exact
            // mode's own rounding.
            assert!(
                c.refined_vs_f64 <= 4.0 * c.exact_vs_f64.max(2.0e-6),
                "{name} {integrator}: {c:?}"
            );
            // The probe really deformed the lattice: a bound at rest would prove little.
            assert!(c.strain > 0.1, "{name} {integrator}: {c:?}");
        }
    }
}

#[test]
fn refined_lengths_survive_a_teleported_node() {
    let (mut m, _) = lattice(Split::Six);
    let mut verlet: Refined<PositionVerlet, 700> = Refined::new(PositionVerlet);
    for _ in 0..10 {
        m.step(&mut verlet, 1.0e-3).unwrap();
    }
    // A top node moved 3 cm up, three times its springs' length: from the stale warm start the
    // Newton steps would leave their basin (r l > 2.2 sends r negative); the move marks the
    // kept lengths stale, and the next step sets them exactly.
    let last = (m.node_count() - 1) as u16;
    let far = m.positions()[last as usize] + Vec3::new(0.0, 0.0, 0.03);
    m.state_mut().set_position(last, far).unwrap();
    let mut exact = m.state().clone();
    let mesh = m.mesh();
    PositionVerlet
        .step(&mesh, m.loads(), &mut exact, 1.0e-4)
        .unwrap();
    m.step(&mut verlet, 1.0e-4).unwrap();
    let (a, b) = (
        m.state().forces()[last as usize],
        exact.forces()[last as usize],
    );
    assert!((a - b).length() <= 1.0e-5 * b.length(), "{a:?} {b:?}");
}

#[test]
fn refined_collapsed_spring_exerts_no_force() {
    let mut m: Box<Model<2, 1>> = Box::new(Model::new());
    m.edit().add_node(Vec3::ZERO, 0.01).unwrap();
    m.edit().add_node(Vec3::new(0.01, 0.0, 0.0), 0.01).unwrap();
    m.edit().add_spring(0, 1, 40.0, 0.1).unwrap();
    m.pin(0).unwrap();
    let mut verlet: Refined<SemiImplicitEuler, 1> = Refined::new(SemiImplicitEuler);
    m.step(&mut verlet, 1.0e-4).unwrap();
    // Both nodes at one point: no direction, so no force (as in the exact mode), and the
    // Newton steps stay finite (r tends to 1 / sqrt(SOFTENING) = 1e12 1/m, not infinity).
    m.state_mut().set_position(1, Vec3::ZERO).unwrap();
    for _ in 0..1000 {
        m.step(&mut verlet, 1.0e-4).unwrap();
        assert_eq!(m.state().forces()[1], Vec3::ZERO);
    }
    assert_eq!(m.positions()[1], Vec3::ZERO);
}

#[test]
fn refined_step_refuses_a_mesh_of_more_springs_and_changes_nothing() {
    let (mut m, _) = lattice(Split::Six);
    let mut small: Refined<SemiImplicitEuler, 10> = Refined::new(SemiImplicitEuler);
    let before = m.state().clone();
    assert_eq!(
        m.step(&mut small, 1.0e-3),
        Err(Error::CapacityExceeded(springmesh::Capacity::Springs))
    );
    assert_eq!(m.positions(), before.positions());
    assert_eq!(m.velocities(), before.velocities());
}
