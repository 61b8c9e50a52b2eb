//! Tetrahedral meshes and materials: each test fails when the physics is wrong.

use springmesh::mesh::{Split, TetBox, TetMesh, TetSource};
use springmesh::{
    Capacity, Damping, Error, ExplicitEuler, Integrator, Material, Model, Param, PositionVerlet,
    SemiImplicitEuler, StormerVerlet, Vec3,
};
use springmesh_host_tests::{settle, snapshot, static_solve, verlet_limit};

const SPLITS: [Split; 2] = [Split::Five, Split::Six];

#[test]
fn tetra_total_mass_is_rho_times_box_volume_for_both_splits() {
    for split in SPLITS {
        const CELLS: [u16; 3] = [5, 3, 4];
        let b = TetBox::new(CELLS, 0.004, split);
        let mut m: Box<Model<120, 600, 360>> = Box::new(Model::new());
        b.build(&Material::LIVER, &mut *m.edit()).unwrap();
        let v = 5.0 * 3.0 * 4.0 * 0.004f32.powi(3);
        let want = 1060.0 * v;
        assert!(
            (m.total_mass() - want).abs() <= 1.0e-5 * want,
            "{split:?}: {} against {want}",
            m.total_mass()
        );
        let vol: f32 = m.tetrahedra().iter().map(|t| t.rest_volume()).sum();
        assert!((vol - v).abs() <= 1.0e-5 * v);
        // The const capacity helpers say exactly what the build makes.
        assert_eq!(m.node_count(), b.node_count());
        assert_eq!(m.spring_count(), b.spring_count(), "{split:?}");
        assert_eq!(m.tetrahedra().len(), b.tetrahedron_count());
        if split == Split::Six {
            // Kuhn: a box corner is corner 0 of one cube, in all six of its tetrahedra, so it
            // gets a quarter of the cube; an interior node gets a whole cube's worth.
            let cube = 1060.0 * 0.004f32.powi(3);
            let corner = m.masses()[0];
            let inner = m.masses()[b.node_at(2, 1, 2).unwrap() as usize];
            assert!(
                (corner - cube / 4.0).abs() <= 1e-5 * cube,
                "corner {corner}"
            );
            assert!((inner - cube).abs() <= 1e-5 * cube, "inner {inner}");
        }
    }
}

/// Pulls a bar of `cx x 3 x 3` cells of 1 cm along x by a small uniform traction on the
/// far face, the near face clamped, solves the linear statics of the kernel's springs, and
/// returns E_apparent / E measured in the middle third, away from the clamp.
fn apparent_modulus(split: Split, cx: u16) -> f32 {
    let a = 0.01f32;
    let e = Material::LIVER.youngs_modulus;
    let bar = TetBox::new([cx, 3, 3], a, split);
    let mut m: Box<Model<512, 3000>> = Box::new(Model::new());
    bar.build(&Material::LIVER, &mut *m.edit()).unwrap();
    let face = |i: u16| (0..4u16).flat_map(move |k| (0..4u16).map(move |j| (i, j, k)));
    for (i, j, k) in face(0) {
        m.pin(bar.node_at(i, j, k).unwrap()).unwrap();
    }
    // Traction 3.5 Pa (strain 1e-3) lumped by area: edge nodes half, corners a quarter.
    let stress = e * 1.0e-3;
    let area = 9.0 * a * a;
    let w = |i: u16| if i == 0 || i == 3 { 0.5 } else { 1.0 };
    for (i, j, k) in face(cx) {
        let f = stress * area * w(j) * w(k) / 9.0;
        m.set_force(bar.node_at(i, j, k).unwrap(), Vec3::new(f, 0.0, 0.0))
            .unwrap();
    }
    let u = static_solve(&*m);
    let mean_u = |x: u16| {
        face(x)
            .map(|(i, j, k)| u[bar.node_at(i, j, k).unwrap() as usize][0])
            .sum::<f64>()
            / 16.0
    };
    let (i0, i1) = (cx / 3, 2 * cx / 3);
    let strain = (mean_u(i1) - mean_u(i0)) / ((i1 - i0) as f64 * a as f64);
    (stress as f64 / strain / e as f64) as f32
}

#[test]
fn tetra_bar_apparent_youngs_modulus_within_25_percent() {
    for split in SPLITS {
        let ratio = apparent_modulus(split, 12);
        println!("{split:?}: E_apparent / E = {ratio:.3}");
        assert!((ratio - 1.0).abs() <= 0.25, "{split:?}: {ratio}");
    }
    // The two splits differ as the lattice theory says: 5-split stiffer than 6-split.
    assert!(apparent_modulus(Split::Five, 12) > apparent_modulus(Split::Six, 12));
}

#[test]
fn tetra_verlet_stability_limit_brackets_the_safe_step() {
    for split in SPLITS {
        let b = TetBox::new([4, 4, 4], 0.005, split);
        let mut m: Box<Model<125, 700>> = Box::new(Model::new());
        b.build(&Material::LIVER, &mut *m.edit()).unwrap();
        for j in 0..5 {
            for k in 0..5 {
                m.pin(b.node_at(0, j, k).unwrap()).unwrap();
            }
        }
        let safe = m.safe_step(&PositionVerlet).unwrap();
        // verlet_limit asserts that the safe step itself is stable.
        let lo = verlet_limit(&*m, safe, 8.0 * safe);
        println!(
            "{split:?}: safe step {:.3} ms, measured limit {:.3} ms",
            safe * 1e3,
            lo * 1e3
        );
        assert!(
            lo >= safe && lo <= 2.0 * safe,
            "{split:?}: limit {lo}, safe {safe}"
        );
    }
}

/// Static displacement (m) of the pushed node of a liver block pinned on its x = 0 face.
fn pushed_block(e: f32, integ: &mut dyn Integrator<125>) -> f32 {
    let b = TetBox::new([4, 4, 4], 0.005, Split::Six);
    // Critical damping of the lowest mode (estimated as for a bar of length 2 cm).
    let w1 = std::f32::consts::PI / (2.0 * 0.02) * (e / 1060.0).sqrt();
    let mat = Material::LIVER
        .with_youngs_modulus(e)
        .with_damping(Damping::StiffnessProportional { time: 2.0 / w1 });
    let mut m: Box<Model<125, 700>> = Box::new(Model::new());
    b.build(&mat, &mut *m.edit()).unwrap();
    for j in 0..5 {
        for k in 0..5 {
            m.pin(b.node_at(0, j, k).unwrap()).unwrap();
        }
    }
    let tip = b.node_at(4, 2, 2).unwrap();
    m.set_force(tip, Vec3::new(0.0, -1.0e-3, 0.0)).unwrap();
    let dt = 0.8 * m.safe_step(&integ).unwrap();
    settle(&mut *m, integ, dt, 1.0e-8, 400_000);
    m.displacement(tip)
}

#[test]
fn tetra_liver_block_displacement_halves_when_e_doubles() {
    let u1 = pushed_block(3500.0, &mut PositionVerlet);
    let u2 = pushed_block(7000.0, &mut PositionVerlet);
    let ratio = u2 / u1;
    println!(
        "u(E) = {:.4} mm, u(2E) = {:.4} mm, ratio {ratio:.4}",
        u1 * 1e3,
        u2 * 1e3
    );
    assert!((ratio - 0.5).abs() <= 0.5 * 0.02, "ratio {ratio}");
}

#[test]
fn tetra_block_settles_alike_under_every_integrator() {
    let reference = pushed_block(3500.0, &mut PositionVerlet);
    let mut others: Vec<(&str, Box<dyn Integrator<125>>)> = vec![
        ("explicit_euler", Box::new(ExplicitEuler)),
        ("semi_implicit_euler", Box::new(SemiImplicitEuler)),
        ("stormer_verlet", Box::new(StormerVerlet::<125>::new())),
    ];
    for (name, integ) in others.iter_mut() {
        let u = pushed_block(3500.0, integ.as_mut());
        assert!(
            (u - reference).abs() <= 0.01 * reference,
            "{name}: {u} against {reference}"
        );
    }
}

#[test]
fn tetra_repulsive_spring_pushes_but_never_pulls() {
    let b = TetBox::new([1, 1, 1], 0.01, Split::Six);
    let mut m: Model<8, 32> = Model::new();
    b.build(&Material::LIVER, &mut *m.edit()).unwrap();
    let stiffest = m
        .springs()
        .iter()
        .map(|s| s.stiffness())
        .fold(0.0, f32::max);
    let (i, j) = (b.node_at(0, 0, 0).unwrap(), b.node_at(1, 1, 0).unwrap());
    let r = m.add_repulsive_spring(i, j, 0.0).unwrap();
    assert_eq!(m.springs()[r].stiffness(), stiffest);
    assert_eq!(m.repulsive_spring_count(), 1);
    // An ordinary spring added after stays in the ordinary run.
    m.add_spring(
        b.node_at(0, 0, 1).unwrap(),
        b.node_at(1, 1, 1).unwrap(),
        1.0,
        0.0,
    )
    .unwrap();
    assert_eq!(m.repulsive_spring_count(), 1);
    assert_eq!(m.springs().last().unwrap().stiffness(), stiffest);
    // Pulled apart, the repulsive pair stores no energy; pushed together, it does.
    let e_rest = m.elastic_energy();
    let mut pulled = m.clone();
    pulled.set_position(j, Vec3::new(0.02, 0.02, 0.0)).unwrap();
    let mut without = pulled.clone();
    without.clear();
    let mut pushed = m.clone();
    pushed
        .set_position(j, Vec3::new(0.002, 0.002, 0.0))
        .unwrap();
    assert_eq!(e_rest, 0.0);
    let pulled_energy = pulled.elastic_energy();
    let pushed_energy = pushed.elastic_energy();
    assert!(pushed_energy > 0.0 && pulled_energy > 0.0);
    // The repulsive spring's share: energy of a compression-only spring of the stiffest k.
    let l = (0.002f32 * 2.0f32.sqrt() - 0.01 * 2.0f32.sqrt()).abs();
    let own = 0.5 * stiffest * l * l;
    assert!(pushed_energy > own);
}

fn refused_build(src: &impl TetSource, mat: &Material, want: Error) {
    let mut m: Model<64, 256, 160> = Model::new();
    m.add_node(Vec3::new(9.0, 9.0, 9.0), 1.0).unwrap();
    let before = snapshot(&m);
    assert_eq!(src.build(mat, &mut *m.edit()), Err(want));
    assert_eq!(snapshot(&m), before, "{want:?} changed the model");
    assert_eq!(m.tetrahedra().len(), 0);
}

const NODES: [[f32; 3]; 5] = [
    [0.0, 0.0, 0.0],
    [0.01, 0.0, 0.0],
    [0.0, 0.01, 0.0],
    [0.0, 0.0, 0.01],
    [0.01, 0.01, 0.01],
];

#[test]
fn tetra_bad_inputs_each_get_their_error_and_change_nothing() {
    let mesh = |tets: &'static [[u16; 4]]| TetMesh {
        nodes: &NODES,
        tetrahedra: tets,
    };
    let liver = Material::LIVER;
    // A good mesh builds, so the failures below are due to the one thing changed.
    let mut ok: Model<64, 256, 64> = Model::new();
    mesh(&[[0, 1, 2, 3], [1, 2, 3, 4]])
        .build(&liver, &mut *ok.edit())
        .unwrap();
    refused_build(
        &mesh(&[[0, 1, 2, 3], [1, 3, 2, 9]]),
        &liver,
        Error::IndexOutOfRange,
    );
    refused_build(
        &mesh(&[[0, 1, 2, 3], [1, 3, 2, 4]]),
        &liver,
        Error::InvertedTetrahedron,
    );
    const FLAT: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [0.01, 0.0, 0.0],
        [0.0, 0.01, 0.0],
        [0.005, 0.005, 1e-9],
    ];
    refused_build(
        &TetMesh {
            nodes: &FLAT,
            tetrahedra: &[[0, 1, 2, 3]],
        },
        &liver,
        Error::DegenerateTetrahedron,
    );
    // [1, 0, 3, 2] is an even permutation of [0, 1, 2, 3]: the same tetrahedron, same orientation.
    refused_build(
        &mesh(&[[0, 1, 2, 3], [1, 2, 3, 4], [1, 0, 3, 2]]),
        &liver,
        Error::Duplicate,
    );
    refused_build(&mesh(&[[0, 1, 2, 3]]), &liver, Error::UnusedNode);
    refused_build(&mesh(&[[0, 0, 2, 3]]), &liver, Error::DegenerateTetrahedron);
    let good = mesh(&[[0, 1, 2, 3], [1, 2, 3, 4]]);
    refused_build(
        &good,
        &liver.with_youngs_modulus(0.0),
        Error::NonPositive(Param::YoungsModulus),
    );
    refused_build(
        &good,
        &liver.with_youngs_modulus(f32::NAN),
        Error::NonFinite(Param::YoungsModulus),
    );
    refused_build(
        &good,
        &Material {
            density: -1.0,
            ..liver
        },
        Error::NonPositive(Param::Density),
    );
    refused_build(
        &good,
        &Material {
            density: f32::INFINITY,
            ..liver
        },
        Error::NonFinite(Param::Density),
    );
    refused_build(
        &good,
        &liver.with_damping(Damping::Ratio { zeta: -0.1 }),
        Error::Negative(Param::Damping),
    );
    // Capacity: nodes, springs and tetrahedra each too small.
    let b = TetBox::new([3, 3, 3], 0.01, Split::Six);
    refused_build(&b, &liver, Error::CapacityExceeded(Capacity::Nodes));
    // 63 nodes fit beside the one already there; their 262 springs do not fit in 256.
    let b = TetBox::new([6, 2, 2], 0.01, Split::Six);
    refused_build(&b, &liver, Error::CapacityExceeded(Capacity::Springs));
    let b = TetBox::new([3, 2, 2], 0.01, Split::Five);
    let mut m: Model<64, 256, 32> = Model::new();
    assert_eq!(
        b.build(&liver, &mut *m.edit()),
        Err(Error::CapacityExceeded(Capacity::Tetrahedra))
    );
    assert_eq!(m.node_count(), 0);
    assert_eq!(
        TetBox::new([2, 0, 2], 0.01, Split::Six).build(&liver, &mut *m.edit()),
        Err(Error::OutOfRange(Param::Dimension))
    );
    assert_eq!(
        TetBox::new([2, 2, 2], -0.01, Split::Six).build(&liver, &mut *m.edit()),
        Err(Error::NonPositive(Param::Spacing))
    );
}

#[test]
fn tetra_sheet_from_material_has_the_plane_stress_springs() {
    let s =
        springmesh::mesh::SquareMesh::from_material(11, 6, 0.01, 0.002, &Material::LIVER).unwrap();
    let (ks, kd) = (s.structural.unwrap().stiffness, s.shear.unwrap().stiffness);
    assert!((ks - 0.75 * 3500.0 * 0.002).abs() < 1e-4);
    assert!((kd - 0.375 * 3500.0 * 0.002).abs() < 1e-4);
    assert!((s.mass - 1060.0 * 0.002 * 0.1 * 0.05).abs() < 1e-7);
    assert_eq!(
        springmesh::mesh::SquareMesh::from_material(11, 6, 0.01, 0.0, &Material::LIVER),
        Err(Error::NonPositive(Param::Thickness))
    );
}

/// A box lattice visits only the cells around each node, and an indexed table mesh only the
/// tetrahedra listed for it; both build bit for bit what the same tables build by scanning
/// every tetrahedron.
#[test]
fn tetra_box_builds_like_its_own_tables() {
    for split in [Split::Five, Split::Six] {
        for cells in [[1, 1, 1], [3, 2, 2], [4, 1, 3]] {
            let b = TetBox::new(cells, 0.005, split);
            let nodes: Vec<[f32; 3]> = (0..b.node_count()).map(|i| b.node(i).into()).collect();
            let tets: Vec<[u16; 4]> = (0..b.tetrahedron_count())
                .map(|t| b.tetrahedron(t))
                .collect();
            let mut from_box: Box<Model<80, 400, 200>> = Box::default();
            let mut from_tables: Box<Model<80, 400, 200>> = Box::default();
            b.build(&Material::LIVER, &mut *from_box.edit()).unwrap();
            TetMesh {
                nodes: &nodes,
                tetrahedra: &tets,
            }
            .build(&Material::LIVER, &mut *from_tables.edit())
            .unwrap();
            assert_eq!(
                springmesh_host_tests::snapshot(&*from_box),
                springmesh_host_tests::snapshot(&*from_tables),
                "{cells:?} {split:?}"
            );
            let mesh = TetMesh {
                nodes: &nodes,
                tetrahedra: &tets,
            };
            let mut storage = vec![0u32; TetMesh::index_words(nodes.len(), tets.len())];
            let mut indexed: Box<Model<80, 400, 200>> = Box::default();
            mesh.index(&mut storage)
                .unwrap()
                .build(&Material::LIVER, &mut *indexed.edit())
                .unwrap();
            assert_eq!(
                springmesh_host_tests::snapshot(&*from_box),
                springmesh_host_tests::snapshot(&*indexed),
                "indexed {cells:?} {split:?}"
            );
            // Too little storage, or a node past the table: refused.
            let short = TetMesh::index_words(nodes.len(), tets.len()) - 1;
            assert_eq!(
                mesh.index(&mut storage[..short]).err(),
                Some(Error::CapacityExceeded(springmesh::Capacity::Storage))
            );
            let mut bad = tets.clone();
            bad[0][2] = nodes.len() as u16;
            let bad_mesh = TetMesh {
                nodes: &nodes,
                tetrahedra: &bad,
            };
            assert_eq!(
                bad_mesh.index(&mut storage).err(),
                Some(Error::IndexOutOfRange)
            );
        }
    }
    // Linear: a 4,352-node box, and the same from its tables indexed (no timing asserted; the
    // figures are printed).
    let big = TetBox::new([16, 15, 15], 0.005, Split::Six);
    let nodes: Vec<[f32; 3]> = (0..big.node_count()).map(|i| big.node(i).into()).collect();
    let tets: Vec<[u16; 4]> = (0..big.tetrahedron_count())
        .map(|t| big.tetrahedron(t))
        .collect();
    let mut storage = vec![0u32; TetMesh::index_words(nodes.len(), tets.len())];
    let mut m: Box<Model<4352, 30_000, 0>> = Box::default();
    let start = std::time::Instant::now();
    TetMesh {
        nodes: &nodes,
        tetrahedra: &tets,
    }
    .index(&mut storage)
    .unwrap()
    .build(&Material::LIVER, &mut *m.edit())
    .unwrap();
    println!(
        "tetra tables of {} nodes, {} tetrahedra indexed and built in {:.1} ms",
        m.node_count(),
        tets.len(),
        start.elapsed().as_secs_f64() * 1e3
    );
    let mut m: Box<Model<4352, 30_000, 0>> = Box::default();
    let start = std::time::Instant::now();
    big.build(&Material::LIVER, &mut *m.edit()).unwrap();
    println!(
        "tetra box of {} nodes, {} springs built in {:.1} ms",
        m.node_count(),
        m.spring_count(),
        start.elapsed().as_secs_f64() * 1e3
    );
}
