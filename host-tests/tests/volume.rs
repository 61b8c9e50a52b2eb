//! The volume term ([`springmesh::volume`]): a lattice's apparent Young's modulus and
//! Poisson's ratio, measured by a static stretch of a 16 x 4 x 4-cell bar
//! ([`stretch`](springmesh_host_tests::stretch)), against the material's; its force against
//! its energy; the safe step with it; and the paper's springs-only default left as it was.

use springmesh::mesh::{MeshBuffer, Split, TetBox};
use springmesh::{Error, Material, Model, Param, PositionVerlet, Vec3};
use springmesh_host_tests::stretch::{bar, fit, mean_strain, Apparent, BAR, CELL};
use springmesh_host_tests::{static_solve, verlet_stable};

/// The bar of `split` in `material`, stretched: measured away from the lateral faces (one
/// cell in) and over the whole section.
fn stretched(split: Split, material: &Material) -> (Apparent, Apparent) {
    let (m, _) = bar(split, material);
    let u = static_solve(&m);
    let length = (BAR[0] as f32 * CELL) as f64;
    let width = [1, 2].map(|a| (BAR[a] as f32 * CELL) as f64);
    let e = material.youngs_modulus;
    (
        fit(m.rest_positions(), &u, length, width, CELL as f64, e),
        fit(m.rest_positions(), &u, length, width, 0.0, e),
    )
}

#[test]
fn volume_lattices_take_the_materials_youngs_modulus_and_poissons_ratio() {
    for split in [Split::Six, Split::Five] {
        for nu in [0.25f32, 0.3, 0.35, 0.4, 0.45] {
            let material = Material::LIVER.with_poissons_ratio(nu).with_volume_term();
            let (inside, whole) = stretched(split, &material);
            let e = inside.youngs_modulus / material.youngs_modulus as f64;
            println!(
                "volume {split:?}-split bar, nu {nu}: apparent E {e:.3} E, nu {:.3} (over the \
                 whole section {:.3}), volume change / axial strain {:.3}",
                inside.poissons_ratio, whole.poissons_ratio, inside.volume_ratio
            );
            assert!((e - 1.0).abs() <= 0.05, "{split:?} nu {nu}: E {e}");
            assert!(
                (inside.poissons_ratio - nu as f64).abs() <= 0.02,
                "{split:?} nu {nu}: {inside:?}"
            );
        }
    }
}

#[test]
fn volume_is_off_by_default_and_the_springs_keep_their_own_ratio() {
    // The presets are the paper's springs: no tetrahedron has a volume term, and the
    // 6-split bar has the lattice's own ratio, far from the liver's 0.45.
    let (m, _) = bar(Split::Six, &Material::LIVER);
    assert!(!m.mesh().has_volume_terms());
    assert!(m.mesh().volume_terms().is_empty());
    let (inside, _) = stretched(Split::Six, &Material::LIVER);
    println!(
        "volume off: 6-split bar apparent E {:.3} E, nu {:.3}",
        inside.youngs_modulus / 3500.0,
        inside.poissons_ratio
    );
    assert!(inside.poissons_ratio < 0.1, "{inside:?}");
    assert!(inside.youngs_modulus < 0.9 * 3500.0, "{inside:?}");
}

#[test]
fn volume_below_the_springs_own_ratio_is_refused_and_changes_nothing() {
    let b = TetBox::new([2, 2, 2], CELL, Split::Five);
    let mut buffer: Box<MeshBuffer<27, 200, 40>> = Box::default();
    let low = Material::LIVER.with_poissons_ratio(0.1).with_volume_term();
    assert_eq!(
        b.build(&low, &mut *buffer),
        Err(Error::OutOfRange(Param::PoissonsRatio))
    );
    assert_eq!(buffer.node_count(), 0);
    let past = Material::LIVER.with_poissons_ratio(0.5).with_volume_term();
    assert_eq!(
        b.build(&past, &mut *buffer),
        Err(Error::OutOfRange(Param::PoissonsRatio))
    );
    let nan = Material::LIVER.with_poissons_ratio(f32::NAN);
    assert_eq!(
        b.build(&nan, &mut *buffer),
        Err(Error::NonFinite(Param::PoissonsRatio))
    );
    // Volume terms live in the tetrahedra: a buffer without room for them is refused.
    let mut no_tets: Box<MeshBuffer<27, 200, 0>> = Box::default();
    let keeps = Material::LIVER.with_volume_term();
    assert_eq!(
        b.build(&keeps, &mut *no_tets),
        Err(Error::CapacityExceeded(springmesh::Capacity::Tetrahedra))
    );
    assert!(b.build(&keeps, &mut *buffer).is_ok());
    assert!(buffer.mesh().has_volume_terms());
}

#[test]
fn volume_force_is_minus_the_gradient_of_its_energy() {
    // A 2 x 1 x 1 box of liver at nu = 0.45, every node moved off its rest position, at rest:
    // the force a step reads is minus the gradient of the springs' and volume terms' energy
    // (central differences, in f64 of the f32 energies). Both volume loops: the liver's
    // dampers, and damping by ratio, which leaves the terms without.
    for (material, damped) in [
        (Material::LIVER.with_volume_term(), true),
        (springmesh_host_tests::golden::VOLUME_UNDAMPED, false),
    ] {
        gradient_check(&material, damped);
    }
}

/// The gradient check on `material`, whose volume terms have dampers if `damped`.
fn gradient_check(material: &Material, damped: bool) {
    let b = TetBox::new([2, 1, 1], CELL, Split::Five);
    let mut m: Box<Model<12, 64, 10>> = Box::new(Model::new());
    b.build(material, &mut *m.edit()).unwrap();
    assert_eq!(m.mesh().has_volume_dampers(), damped);
    for i in 0..m.node_count() as u16 {
        let s = i as f32;
        let p = m.rest_positions()[i as usize]
            + Vec3::new((s * 1.7).sin(), (s * 0.9).cos(), (s * 2.3).sin()) * (0.1 * CELL);
        m.set_position(i, p).unwrap();
    }
    let x0 = m.positions().to_vec();
    let mut probe = m.clone();
    probe
        .step(&mut springmesh::SemiImplicitEuler, 1.0e-9)
        .unwrap();
    let f = probe.forces().to_vec();
    let energy = |x: &[Vec3]| {
        let mut e = m.clone();
        for (i, p) in x.iter().enumerate() {
            e.set_position(i as u16, *p).unwrap();
        }
        e.state().elastic_energy(&e.mesh()) as f64
    };
    let h = 1.0e-4 * CELL;
    let mut worst = 0.0f64;
    let scale = f.iter().map(|v| v.length()).fold(0.0, f32::max) as f64;
    for i in 0..x0.len() {
        for a in 0..3 {
            let mut plus = x0.clone();
            let mut minus = x0.clone();
            let unit = [
                Vec3::new(h, 0.0, 0.0),
                Vec3::new(0.0, h, 0.0),
                Vec3::new(0.0, 0.0, h),
            ][a];
            plus[i] += unit;
            minus[i] -= unit;
            let g = (energy(&plus) - energy(&minus)) / (2.0 * h as f64);
            let fa = [f[i].x, f[i].y, f[i].z][a] as f64;
            worst = worst.max((fa + g).abs());
        }
    }
    println!(
        "volume force against -dE/dx (dampers: {damped}): largest difference {:.2e} of {:.2e} N",
        worst, scale
    );
    assert!(worst <= 2e-3 * scale, "{worst} of {scale}");
    // Moving as one body the mesh changes no volume: no damper pulls, springs' or volume
    // terms' (the rate sums g_a . v_a with g_0 = -(g_1 + g_2 + g_3), so a translation cancels
    // to rounding).
    let mut moving = m.clone();
    for i in 0..moving.node_count() as u16 {
        moving.set_velocity(i, Vec3::new(0.3, -0.2, 0.1)).unwrap();
    }
    moving
        .step(&mut springmesh::SemiImplicitEuler, 1.0e-9)
        .unwrap();
    let translated = moving.forces().to_vec();
    let drift = f
        .iter()
        .zip(&translated)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f32::max) as f64;
    println!("  moving as one body at 0.37 m/s: the forces change by {drift:.2e} N");
    assert!(drift <= 1e-5 * scale, "{drift} of {scale}");
}

#[test]
fn volume_safe_step_holds_just_under_its_bound_and_fails_three_times_over() {
    // The 6 x 3 x 3 liver lattice at nu = 0.45: its volume terms are stiffer than its
    // springs, and the bound must count them.
    for split in [Split::Six, Split::Five] {
        let b = TetBox::new([6, 3, 3], CELL, split);
        let mut m: Box<Model<200, 1200, 400>> = Box::new(Model::new());
        b.build(&Material::LIVER.with_volume_term(), &mut *m.edit())
            .unwrap();
        for i in 0..=6 {
            for j in 0..=3 {
                m.pin(b.node_at(i, j, 0).unwrap()).unwrap();
            }
        }
        let bound = m.safe_step(&PositionVerlet).unwrap();
        let mut springs_only: Box<Model<200, 1200, 400>> = Box::new(Model::new());
        b.build(&Material::LIVER, &mut *springs_only.edit())
            .unwrap();
        let without = springs_only.safe_step(&PositionVerlet).unwrap();
        println!(
            "volume {split:?}-split 6 x 3 x 3, nu 0.45: safe step {:.3} ms (springs alone {:.3} ms)",
            bound * 1e3,
            without * 1e3
        );
        assert!(bound < without);
        assert!(
            verlet_stable(&m, 0.95 * bound),
            "{split:?} at 0.95 x {bound}"
        );
        assert!(!verlet_stable(&m, 3.0 * bound), "{split:?} at 3 x {bound}");
    }
}

/// The 6 x 3 x 3 liver lattice of `split` and spacing `cell` (m) in `material`, its z = 0
/// face pinned, under gravity.
fn lattice(split: Split, cell: f32, material: &Material) -> (Box<Model<200, 1200, 400>>, TetBox) {
    let b = TetBox::new([6, 3, 3], cell, split);
    let mut m: Box<Model<200, 1200, 400>> = Box::new(Model::new());
    b.build(material, &mut *m.edit()).unwrap();
    for i in 0..=6 {
        for j in 0..=3 {
            m.pin(b.node_at(i, j, 0).unwrap()).unwrap();
        }
    }
    m.set_gravity(Vec3::new(0.0, 0.0, -9.81)).unwrap();
    (m, b)
}

/// The relative change of the total volume of `m`'s tetrahedra.
fn volume_change(m: &Model<200, 1200, 400>) -> f64 {
    let x = m.positions();
    let (mut v, mut v0) = (0.0f64, 0.0f64);
    for t in m.tetrahedra() {
        let p = t.nodes().map(|i| x[i as usize]);
        v += springmesh::tetrahedron::signed_volume(p) as f64;
        v0 += t.rest_volume() as f64;
    }
    (v - v0) / v0
}

#[test]
fn volume_xpbd_and_pbd_keep_a_nearly_incompressible_lattice_stable_at_1_khz() {
    // nu = 0.49: the volume terms are 50 times stiffer than at 0.25, and the force form's
    // safe step falls below 1 ms; XPBD's and PBD's compliant volume constraints run at 1 ms.
    let dt = 1.0e-3;
    let material = Material::LIVER.with_poissons_ratio(0.49).with_volume_term();
    let (m, b) = lattice(Split::Six, CELL, &material);
    let bound = m.clone().safe_step(&PositionVerlet).unwrap();
    println!(
        "volume nu 0.49, 1 cm 6-split: force-form safe step {:.3} ms",
        bound * 1e3
    );
    assert!(bound < dt);
    assert!(
        !verlet_stable(&m, dt),
        "the force form at 1 ms should diverge"
    );
    let top = b.node_at(3, 1, 3).unwrap();
    for name in ["XPBD", "PBD"] {
        let mut changes = Vec::new();
        for material in [material, Material::LIVER] {
            let (mut m, _) = lattice(Split::Six, CELL, &material);
            m.set_force(top, Vec3::new(0.0, 0.0, -0.05)).unwrap();
            let mut xpbd: Box<springmesh::Xpbd<200, 1200, 400>> = Box::default();
            let mut pbd: Box<springmesh::Pbd<200, 400>> = Box::default();
            for _ in 0..1000 {
                match name {
                    "XPBD" => m.step(&mut *xpbd, dt).unwrap(),
                    _ => m.step(&mut *pbd, dt).unwrap(),
                };
            }
            assert!(m.positions().iter().all(|p| p.is_finite()));
            let sag = m.rest_positions()[top as usize].z - m.positions()[top as usize].z;
            changes.push((volume_change(&m), sag));
        }
        println!(
            "volume {name} at 1 ms, 1 s under gravity and 0.05 N: volume change {:.2e} with nu \
             0.49, {:.2e} with springs alone; the pushed node sank {:.2} mm and {:.2} mm",
            changes[0].0,
            changes[1].0,
            changes[0].1 * 1e3,
            changes[1].1 * 1e3
        );
        assert!(
            changes[0].0.abs() < 0.2 * changes[1].0.abs(),
            "{name}: {changes:?}"
        );
    }
}

#[test]
fn volume_force_form_step_by_poissons_ratio() {
    // Which integrator for which nu: the force form's Gershgorin step for the liver lattice
    // at 1 cm and 5 mm; where it is under 1 ms, a 1 kHz loop needs XPBD (or implicit Euler).
    for cell in [0.01f32, 0.005] {
        let mut last = f32::INFINITY;
        for nu in [0.25f32, 0.35, 0.45, 0.49] {
            let material = Material::LIVER.with_poissons_ratio(nu).with_volume_term();
            let (mut m, _) = lattice(Split::Six, cell, &material);
            let step = m.safe_step(&PositionVerlet).unwrap();
            println!(
                "volume step {:.0} mm 6-split, nu {nu}: position Verlet {:.3} ms",
                cell * 1e3,
                step * 1e3
            );
            assert!(step < last);
            last = step;
        }
    }
}

#[test]
fn volume_probe_press_slope_matches_the_static_stiffness_at_nu_0_45() {
    // Issue 7's slow press, on the 1 cm liver lattice with its volume terms: the probe's
    // force against the pressed node's displacement, against the independent linear static
    // solve (springs and volume terms, f64).
    for split in [Split::Six, Split::Five] {
        let dt = 5.0e-4;
        let material = Material::LIVER.with_volume_term();
        let (mut m, b) = lattice(split, CELL, &material);
        m.set_gravity(Vec3::ZERO).unwrap();
        let top = b.node_at(3, 1, 3).unwrap();
        m.set_force(top, Vec3::new(0.0, 0.0, -1.0)).unwrap();
        let k_static = 1.0 / static_solve(&*m)[top as usize][2].abs();
        m.clear_forces();
        let settings = springmesh_host_tests::lattice::probe_settings(&mut *m, dt);
        let mut probe: springmesh::Probe<8> = m.new_probe(settings).unwrap();
        let surface = m.rest_positions()[top as usize];
        let r = 0.005;
        // Press 0.5 mm over 3 s: quasi-static against the lattice's first modes, and within
        // the linear range of the 1 cm springs that the static solve assumes.
        let steps = 6000;
        // Each sample is the mean over 100 ticks: the stiff contact chatters between ticks.
        let mut samples = Vec::new();
        let (mut su, mut sf) = (0.0f64, 0.0f64);
        for k in 0..steps {
            let depth = 0.0005 * k as f32 / steps as f32;
            let tool = springmesh::Tool {
                position: surface + Vec3::new(0.0, 0.0, r - depth),
                radius: r,
            };
            let f = probe.tick(&m.mesh(), m.state(), tool).unwrap();
            m.step_with(&mut PositionVerlet, &probe, dt).unwrap();
            su += (m.rest_positions()[top as usize].z - m.positions()[top as usize].z) as f64;
            sf += f.z as f64;
            if k % 100 == 99 {
                if k > steps / 5 {
                    samples.push((su / 100.0, sf / 100.0));
                }
                (su, sf) = (0.0, 0.0);
            }
        }
        let slope = springmesh_host_tests::slope(&samples);
        println!(
            "volume probe {split:?}-split, nu 0.45: slope {slope:.3} N/m, static stiffness {k_static:.3} N/m"
        );
        assert!(
            (slope - k_static).abs() <= 0.05 * k_static,
            "{split:?}: slope {slope} against {k_static}"
        );
    }
}

#[test]
fn volume_tetgen_bar_takes_the_materials_youngs_modulus_and_poissons_ratio() {
    // The 16 x 4 x 4 cm bar meshed by TetGen as the coarse lobe is (host-tests/data/bar.poly:
    // `tetgen -pq1.6/15a3e-7`, 800 nodes, 2819 tetrahedra) and built as `bake` builds it: its
    // springs and volume terms fitted tetrahedron by tetrahedron, then scaled by its relaxed
    // response (homogenize). Pulled by 2e-3 E over its far face, each face triangle's area in
    // thirds to its corners. Three in four of its nodes lie on the surface, so the strains are
    // the tetrahedra's, averaged by volume over the middle third and the middle section
    // (`mean_strain`); `fit`'s nodal least squares, which weighs each node alike, is printed
    // beside them.
    use springmesh_host_tests::bake;
    use springmesh_host_tests::import::{read_tetgen, Limits};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let mesh = read_tetgen(
        &dir.join("bar.1.node"),
        &dir.join("bar.1.ele"),
        Limits::default(),
    )
    .unwrap();
    let (length, width) = (0.16f64, [0.04f64, 0.04]);
    for nu in [None, Some(0.25f32), Some(0.35), Some(0.45)] {
        let material = match nu {
            None => Material::LIVER,
            Some(n) => Material::LIVER.with_poissons_ratio(n).with_volume_term(),
        };
        let pins = bake::Pins {
            x_below: 1.0e-4,
            ..bake::Pins::NONE
        };
        let mut m = bake::build(&mesh, &material, &pins).unwrap();
        let rest = m.rest_positions().to_vec();
        let far = |i: u16| rest[i as usize].x as f64 > length - 1.0e-4;
        let mut force = vec![0.0f32; rest.len()];
        for t in m.tetrahedra() {
            let n = t.nodes();
            for skip in 0..4 {
                let f: Vec<u16> = (0..4).filter(|&k| k != skip).map(|k| n[k]).collect();
                if f.iter().all(|&i| far(i)) {
                    let (a, b, c) = (
                        rest[f[0] as usize],
                        rest[f[1] as usize],
                        rest[f[2] as usize],
                    );
                    let area = 0.5 * (b - a).cross(c - a).length();
                    for &i in &f {
                        force[i as usize] += springmesh_host_tests::stretch::TRACTION
                            * material.youngs_modulus
                            * area
                            / 3.0;
                    }
                }
            }
        }
        for (i, f) in force.iter().enumerate() {
            if *f != 0.0 {
                m.set_force(i as u16, Vec3::new(*f, 0.0, 0.0)).unwrap();
            }
        }
        let u = static_solve(&*m);
        let inside = fit(
            m.rest_positions(),
            &u,
            length,
            width,
            CELL as f64,
            material.youngs_modulus,
        );
        let whole = fit(
            m.rest_positions(),
            &u,
            length,
            width,
            0.0,
            material.youngs_modulus,
        );
        let tets: Vec<[u16; 4]> = m.tetrahedra().iter().map(|t| t.nodes()).collect();
        let mean = mean_strain(
            m.rest_positions(),
            &tets,
            &u,
            length,
            material.youngs_modulus,
        );
        let e = mean.youngs_modulus / material.youngs_modulus as f64;
        println!(
            "volume TetGen bar, nu {nu:?}: apparent E {e:.3} E, nu {:.3} (nodal fits: E {:.3} E, \
             nu {:.3} inside, {:.3} over the whole section)",
            mean.poissons_ratio,
            inside.youngs_modulus / material.youngs_modulus as f64,
            inside.poissons_ratio,
            whole.poissons_ratio
        );
        if let Some(nu) = nu {
            assert!((e - 1.0).abs() <= 0.05, "nu {nu}: E {e}");
            assert!(
                (mean.poissons_ratio - nu as f64).abs() <= 0.02,
                "nu {nu}: {mean:?}"
            );
        }
    }
}

#[test]
fn volume_baked_lobe_takes_the_materials_youngs_modulus_and_poissons_ratio_on_each_axis() {
    // The sample lobe (host-tests/data/lobe.1, 840 nodes) built as `bake --poissons-ratio`
    // builds it. A lobe cannot be stretched like a bar, but a uniform stress on its free
    // surface strains a homogeneous isotropic body uniformly whatever its shape: pulled along
    // each axis, each should show E, and its two lateral axes nu on average. The calibration
    // sets only the means over the three axes, so each axis on its own is a check.
    use springmesh_host_tests::bake;
    use springmesh_host_tests::homogenize::axes;
    use springmesh_host_tests::import::{read_tetgen, Limits};
    // The coarse lobe (139 nodes, two or three tetrahedra through) is printed, not asserted:
    // at that size it is a structure more than a material.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    for (name, checked) in [("lobe", true), ("lobe_coarse", false)] {
        let mesh = read_tetgen(
            &dir.join(format!("{name}.1.node")),
            &dir.join(format!("{name}.1.ele")),
            Limits::default(),
        )
        .unwrap();
        for nu in [None, Some(0.25f32), Some(0.35), Some(0.45)] {
            let material = match nu {
                None => Material::LIVER,
                Some(n) => Material::LIVER.with_poissons_ratio(n).with_volume_term(),
            };
            let m = bake::build(&mesh, &material, &bake::Pins::NONE).unwrap();
            let a = axes(&*m);
            let e = a.map(|(e, _)| e / material.youngs_modulus as f64);
            let lateral = a.map(|(_, n)| 0.5 * (n[0] + n[1]));
            let mean_e = e.iter().sum::<f64>() / 3.0;
            let mean_nu = lateral.iter().sum::<f64>() / 3.0;
            println!(
            "volume {name}, nu {nu:?}: E along x, y, z {:.3} {:.3} {:.3} E (mean {mean_e:.3}), \
             nu {:.3} {:.3} {:.3} (mean {mean_nu:.3})",
            e[0], e[1], e[2], lateral[0], lateral[1], lateral[2]
        );
            if let (Some(nu), true) = (nu, checked) {
                assert!((mean_e - 1.0).abs() <= 0.05, "nu {nu}: E {e:?}");
                assert!((mean_nu - nu as f64).abs() <= 0.02, "nu {nu}: {lateral:?}");
                for (&ea, &na) in e.iter().zip(&lateral) {
                    assert!((na - nu as f64).abs() <= 0.02, "nu {nu}: {lateral:?}");
                    // At 0.25 the lobe's fitted springs alone contract more than asked (0.263)
                    // and are blended back toward Lloyd's, which are anisotropic.
                    if nu >= 0.35 {
                        assert!((ea - 1.0).abs() <= 0.05, "nu {nu}: E {e:?}");
                    }
                }
            }
        }
    }
}

#[test]
fn volume_dampers_are_a_property_of_the_tables_built_or_baked() {
    // Which volume loop a step takes follows the tables: a mesh built with the liver's
    // dampers has them, one damped by ratio has none, and the same tables lent as baked ones
    // say the same; one damper anywhere makes it the damped loop.
    use springmesh::mesh::BakedMesh;
    use springmesh::volume::VolumeTerm;
    let b = TetBox::new([2, 1, 1], CELL, Split::Five);
    for (material, damped) in [
        (Material::LIVER.with_volume_term(), true),
        (springmesh_host_tests::golden::VOLUME_UNDAMPED, false),
    ] {
        let mut buffer: Box<MeshBuffer<12, 64, 10>> = Box::new(MeshBuffer::new());
        b.build(&material, &mut buffer).unwrap();
        let mesh = buffer.mesh();
        assert!(mesh.has_volume_terms());
        assert_eq!(mesh.has_volume_dampers(), damped);
        let mut terms: Vec<VolumeTerm> = mesh.volume_terms().to_vec();
        let baked = |terms: &[VolumeTerm]| {
            BakedMesh {
                positions: mesh.rest_positions(),
                masses: mesh.masses(),
                inverse_masses: mesh.inverse_masses(),
                springs: mesh.springs(),
                tetrahedra: mesh.tetrahedra(),
                volume_terms: terms,
            }
            .mesh()
            .unwrap()
            .has_volume_dampers()
        };
        assert_eq!(baked(&terms), damped);
        let last = terms.len() - 1;
        terms[last] = VolumeTerm::new(terms[last].stiffness, 1.0e-3);
        assert!(baked(&terms));
    }
}
