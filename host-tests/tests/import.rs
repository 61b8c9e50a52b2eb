//! Mesh import (TetGen, gmsh), reordering and baking.

use springmesh::mesh::{TetMesh, TetSource};
use springmesh::{Material, Model, State};
use springmesh_host_tests::bake;
use springmesh_host_tests::import::{self, ImportError, Imported, Limits, Problem};
use std::path::{Path, PathBuf};

use springmesh_host_tests::golden::lobe as baked;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(name)
}

/// A baked mesh the scenarios crate holds (the firmware reads the same file).
#[cfg(feature = "libm")]
fn baked_file(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios/data")
        .join(name)
}

fn sample() -> Imported {
    import::read_tetgen(&data("lobe.1.node"), &data("lobe.1.ele"), Limits::default()).unwrap()
}

/// Volume (m^3) enclosed by the TetGen input surface `lobe.smesh`, by the divergence theorem
/// in f64: independent of the tetrahedra.
fn surface_volume() -> f64 {
    let text = std::fs::read_to_string(data("lobe.smesh")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    let n = rows[0][0] as usize;
    let v = &rows[1..=n];
    let tris = rows[n + 1][0] as usize;
    let signed: f64 = rows[n + 2..n + 2 + tris]
        .iter()
        .map(|t| {
            let (a, b, c) = (&v[t[1] as usize], &v[t[2] as usize], &v[t[3] as usize]);
            let cross = [
                a[2] * b[3] - a[3] * b[2],
                a[3] * b[1] - a[1] * b[3],
                a[1] * b[2] - a[2] * b[1],
            ];
            (cross[0] * c[1] + cross[1] * c[2] + cross[2] * c[3]) / 6.0
        })
        .sum();
    signed.abs()
}

/// Data lines of a TetGen file, counted without the importer: all non-comment lines but the
/// header.
fn data_lines(name: &str) -> usize {
    std::fs::read_to_string(data(name))
        .unwrap()
        .lines()
        .filter(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
        .count()
        - 1
}

#[test]
fn import_sample_counts_volume_and_mass_match_independent_values() {
    let mesh = sample();
    assert_eq!(mesh.nodes.len(), data_lines("lobe.1.node"));
    assert_eq!(mesh.tetrahedra.len(), data_lines("lobe.1.ele"));
    assert_eq!((mesh.nodes.len(), mesh.tetrahedra.len()), (840, 3243));
    let m = bake::build(&mesh, &Material::LIVER, &bake::Pins::NONE).unwrap();
    let volume: f64 = m.tetrahedra().iter().map(|t| t.rest_volume() as f64).sum();
    let want = surface_volume();
    println!(
        "volume: tetrahedra {volume:.6e} m^3, surface {want:.6e} m^3; mass {:.6} kg",
        m.total_mass()
    );
    assert!(
        (volume - want).abs() <= 1e-5 * want,
        "{volume} against {want}"
    );
    let mass = 1060.0 * want;
    assert!((m.total_mass() as f64 - mass).abs() <= 1e-5 * mass);
}

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("springmesh-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const NODES: &str =
    "# five nodes\n5 3 0 0\n1 0 0 0\n2 0.01 0 0\n3 0 0.01 0\n4 0 0 0.01\n5 0.01 0.01 0.01\n";

fn tetgen(case: &str, nodes: &str, ele: &str, limits: Limits) -> Result<Imported, ImportError> {
    let n = write(&format!("{case}.node"), nodes);
    let e = write(&format!("{case}.ele"), ele);
    import::read_tetgen(&n, &e, limits)
}

fn fails(r: Result<Imported, ImportError>, file_ends: &str, line: usize, problem: Problem) {
    let e = r.expect_err("should have failed");
    assert!(e.file.to_string_lossy().ends_with(file_ends), "{e}");
    assert_eq!((e.line, &e.problem), (line, &problem), "{e}");
    // Line 0 is the file as a whole (a gmsh file, a header): named without a line.
    let at = match line {
        0 => format!("{file_ends}: "),
        line => format!("{file_ends}:{line}: "),
    };
    assert!(e.to_string().contains(&at), "{e}");
}

#[test]
fn import_bad_files_each_give_their_error_naming_the_line() {
    let good = "2 4 0\n1 1 2 3 4\n2 2 3 4 5\n";
    let ok = tetgen("good", NODES, good, Limits::default()).unwrap();
    assert_eq!(
        (ok.nodes.len(), ok.tetrahedra.len(), ok.reoriented.len()),
        (5, 2, 0)
    );
    fails(
        tetgen(
            "missing",
            NODES,
            "2 4 0\n1 1 2 3 4\n2 2 3 4 9\n",
            Limits::default(),
        ),
        "missing.ele",
        3,
        Problem::MissingNode(9),
    );
    fails(
        tetgen(
            "range",
            NODES,
            "2 4 0\n1 1 2 3 4\n2 0 3 4 5\n",
            Limits::default(),
        ),
        "range.ele",
        3,
        Problem::IndexOutOfRange(0),
    );
    let flat = "4 3 0 0\n1 0 0 0\n2 0.01 0 0\n3 0 0.01 0\n4 0.005 0.005 0\n";
    let r = tetgen("flat", flat, "1 4 0\n1 1 2 3 4\n", Limits::default());
    assert!(
        matches!(
            r,
            Err(ImportError {
                line: 2,
                problem: Problem::DegenerateTetrahedron(_),
                ..
            })
        ),
        "{r:?}"
    );
    fails(
        tetgen(
            "dup",
            NODES,
            "3 4 0\n1 1 2 3 4\n2 2 3 4 5\n3 2 1 4 3\n",
            Limits::default(),
        ),
        "dup.ele",
        4,
        Problem::DuplicateTetrahedron(2),
    );
    let twice = "5 3 0 0\n1 0 0 0\n2 0.01 0 0\n2 0 0.01 0\n4 0 0 0.01\n5 0.01 0.01 0.01\n";
    fails(
        tetgen("twice", twice, good, Limits::default()),
        "twice.node",
        4,
        Problem::DuplicateNode(2, 3),
    );
    fails(
        tetgen("unused", NODES, "1 4 0\n1 1 2 3 4\n", Limits::default()),
        "unused.node",
        7,
        Problem::UnusedNode(5),
    );
    fails(
        tetgen(
            "many",
            NODES,
            good,
            Limits {
                nodes: 4,
                tetrahedra: 10,
            },
        ),
        "many.node",
        0,
        Problem::TooMany("nodes", 5, 4),
    );
    fails(
        tetgen(
            "manytets",
            NODES,
            good,
            Limits {
                nodes: 10,
                tetrahedra: 1,
            },
        ),
        "manytets.ele",
        0,
        Problem::TooMany("tetrahedra", 2, 1),
    );
    let r = tetgen(
        "syntax",
        "5 3 0 0\n1 0 0 0\n2 0.01 abc 0\n",
        good,
        Limits::default(),
    );
    assert!(
        matches!(
            r,
            Err(ImportError {
                line: 3,
                problem: Problem::Syntax(_),
                ..
            })
        ),
        "{r:?}"
    );
    // Inverted: not an error; turned over and reported.
    let inv = tetgen(
        "inverted",
        NODES,
        "2 4 0\n1 1 3 2 4\n2 2 3 4 5\n",
        Limits::default(),
    )
    .unwrap();
    assert_eq!(inv.reoriented, vec![0]);
    let mut m: Model<5, 16, 2> = Model::new();
    TetMesh {
        nodes: &inv.nodes,
        tetrahedra: &inv.tetrahedra,
    }
    .build(&Material::LIVER, &mut *m.edit())
    .unwrap();
}

/// A unit-ish cube of 5 tetrahedra in gmsh 4.1 ASCII, 2 node blocks, a triangle block that is
/// skipped, and tags that start at 10.
const MSH: &str = "$MeshFormat
4.1 0 8
$EndMeshFormat
$Nodes
2 8 10 17
3 1 0 4
10
11
12
13
0 0 0
0.01 0 0
0 0.01 0
0.01 0.01 0
3 2 0 4
14
15
16
17
0 0 0.01
0.01 0 0.01
0 0.01 0.01
0.01 0.01 0.01
$EndNodes
$Elements
2 6 1 6
2 1 2 1
1 10 11 12
3 1 4 5
2 10 11 12 14
3 13 12 11 17
4 14 17 16 12
5 15 11 17 14
6 11 17 12 14
$EndElements
";

/// The cube of [`MSH`] written as a binary gmsh 4.1 file (little-endian, 8-byte size_t): what
/// gmsh writes with `-bin`, laid out as its manual gives the format.
fn binary_cube() -> Vec<u8> {
    let mut b = b"$MeshFormat\n4.1 1 8\n".to_vec();
    b.extend(1i32.to_le_bytes());
    b.extend(b"\n$EndMeshFormat\n$Nodes\n");
    let size = |b: &mut Vec<u8>, v: u64| b.extend(v.to_le_bytes());
    let int = |b: &mut Vec<u8>, v: i32| b.extend(v.to_le_bytes());
    for v in [2u64, 8, 10, 17] {
        size(&mut b, v);
    }
    let corners = [[0.0, 0.0], [0.01, 0.0], [0.0, 0.01], [0.01, 0.01]];
    for (block, z) in [(1, 0.0f64), (2, 0.01)] {
        int(&mut b, 3);
        int(&mut b, block);
        int(&mut b, 0);
        size(&mut b, 4);
        for k in 0..4 {
            size(&mut b, 10 + 4 * (block as u64 - 1) + k);
        }
        for [x, y] in corners {
            for c in [x, y, z] {
                b.extend(c.to_le_bytes());
            }
        }
    }
    b.extend(b"\n$EndNodes\n$Elements\n");
    for v in [2u64, 6, 1, 6] {
        size(&mut b, v);
    }
    // A boundary triangle, skipped, then the five tetrahedra.
    int(&mut b, 2);
    int(&mut b, 1);
    int(&mut b, 2);
    size(&mut b, 1);
    for v in [1u64, 10, 11, 12] {
        size(&mut b, v);
    }
    int(&mut b, 3);
    int(&mut b, 1);
    int(&mut b, 4);
    size(&mut b, 5);
    for (tag, t) in [
        (2u64, [10u64, 11, 12, 14]),
        (3, [13, 12, 11, 17]),
        (4, [14, 17, 16, 12]),
        (5, [15, 11, 17, 14]),
        (6, [11, 17, 12, 14]),
    ] {
        size(&mut b, tag);
        for n in t {
            size(&mut b, n);
        }
    }
    b.extend(b"\n$EndElements\n");
    b
}

#[test]
fn import_gmsh_reads_4_1_ascii_and_binary_and_names_what_is_wrong() {
    let p = write("cube.msh", MSH);
    let mesh = import::read_gmsh(&p, Limits::default()).unwrap();
    assert_eq!((mesh.nodes.len(), mesh.tetrahedra.len()), (8, 5));
    let mut m: Model<8, 32, 5> = Model::new();
    TetMesh {
        nodes: &mesh.nodes,
        tetrahedra: &mesh.tetrahedra,
    }
    .build(&Material::LIVER, &mut *m.edit())
    .unwrap();
    let v: f32 = m.tetrahedra().iter().map(|t| t.rest_volume()).sum();
    assert!((v - 1e-6).abs() < 1e-11, "volume {v}");
    // The same cube in binary reads to the same mesh, bit for bit.
    let bin = write("cube_binary.msh", "");
    std::fs::write(&bin, binary_cube()).unwrap();
    let from_binary = import::read_gmsh(&bin, Limits::default()).unwrap();
    assert_eq!(from_binary.nodes, mesh.nodes);
    assert_eq!(from_binary.tetrahedra, mesh.tetrahedra);
    let old = write("old.msh", &MSH.replace("4.1 0 8", "2.2 0 8"));
    let e = import::read_gmsh(&old, Limits::default()).unwrap_err();
    assert!(matches!(e.problem, Problem::Syntax(_)), "{e}");
    let missing = write(
        "missing.msh",
        &MSH.replace("4 14 17 16 12", "4 14 17 16 99"),
    );
    fails(
        import::read_gmsh(&missing, Limits::default()),
        "missing.msh",
        0,
        Problem::MissingNode(99),
    );
}

/// [`MSH`] with its elements replaced by `elements` (the `$Elements` section's body).
fn msh_with_elements(elements: &str) -> String {
    let start = MSH.find("$Elements\n").unwrap() + "$Elements\n".len();
    let end = MSH.find("$EndElements").unwrap();
    format!("{}{elements}{}", &MSH[..start], &MSH[end..])
}

/// A second-order volume and other volume elements are refused by name; a file with only
/// surface elements says that it has no tetrahedra and why; a file mshio cannot parse keeps
/// mshio's whole message, the element it stopped at among it.
#[test]
fn import_gmsh_refuses_unsupported_elements_by_name() {
    let tet10 = write(
        "tet10.msh",
        &msh_with_elements(
            "2 2 1 2\n2 1 2 1\n1 10 11 12\n3 1 11 1\n2 10 11 12 14 13 15 16 17 10 11\n",
        ),
    );
    let e = import::read_gmsh(&tet10, Limits::default())
        .unwrap_err()
        .to_string();
    println!("{e}");
    assert!(
        e.contains("1 Tet10 elements") && e.contains("-order 1"),
        "{e}"
    );
    let hex = write(
        "hex.msh",
        &msh_with_elements("1 1 1 1\n3 1 5 1\n1 10 11 13 12 14 15 17 16\n"),
    );
    let e = import::read_gmsh(&hex, Limits::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("Hex8") && e.contains("hexahedra") && e.contains("Tet4"),
        "{e}"
    );
    let surface = write(
        "surface.msh",
        &msh_with_elements("1 1 1 1\n2 1 2 1\n1 10 11 12\n"),
    );
    let e = import::read_gmsh(&surface, Limits::default())
        .unwrap_err()
        .to_string();
    println!("{e}");
    assert!(
        e.contains("no tetrahedra") && e.contains("Physical Volume"),
        "{e}"
    );
    // Cut in the middle of an element: mshio's message names where it stopped.
    let cut = MSH.find("4 14 17 16 12").unwrap();
    let truncated = write("truncated.msh", &MSH[..cut + 4]);
    let e = import::read_gmsh(&truncated, Limits::default())
        .unwrap_err()
        .to_string();
    println!("{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.matches(": ").count() >= 2,
        "the chain, not its first line: {e}"
    );
}

#[test]
fn import_reordering_shrinks_the_bandwidth_and_keeps_the_mesh() {
    let mesh = sample();
    let r = import::reverse_cuthill_mckee(&mesh);
    let (before, after) = (import::bandwidth(&mesh), import::bandwidth(&r));
    println!("bandwidth {before} -> {after}");
    assert!(after * 2 < before, "{before} -> {after}");
    let mut a: Vec<[u32; 3]> = mesh.nodes.iter().map(|p| p.map(f32::to_bits)).collect();
    let mut b: Vec<[u32; 3]> = r.nodes.iter().map(|p| p.map(f32::to_bits)).collect();
    a.sort_unstable();
    b.sort_unstable();
    assert_eq!(a, b);
    assert_eq!(r.tetrahedra.len(), mesh.tetrahedra.len());
}

/// The baked tables hold libm's bits: with the micromath backend a run-time build differs in
/// the last bits of its roots, so the bit-for-bit checks run with libm only.
#[cfg(feature = "libm")]
mod bit_for_bit {
    use super::*;
    use springmesh::{Integrator, Loads, Pbd, PositionVerlet, State};

    type Lobe = Model<{ baked::NODES }, { baked::SPRINGS }, { baked::TETRAHEDRA }>;

    /// The baked sample as the firmware would build it without baking: import, reorder, build,
    /// pin (the bake command's arguments: liver, x < -0.02 m pinned).
    fn runtime() -> Box<Lobe> {
        let mesh = import::reverse_cuthill_mckee(&sample());
        let mut m: Box<Lobe> = Box::new(Model::new());
        TetMesh {
            nodes: &mesh.nodes,
            tetrahedra: &mesh.tetrahedra,
        }
        .build(&Material::LIVER, &mut *m.edit())
        .unwrap();
        let pins: Vec<u16> = (0..m.node_count() as u16)
            .filter(|&i| m.rest_positions()[i as usize].x < -0.02)
            .collect();
        m.pin_all(&pins).unwrap();
        m
    }

    #[test]
    fn import_baked_mesh_steps_from_its_tables_bit_for_bit_like_the_runtime_build() {
        // The baked mesh is read where it lies: no copy into a buffer.
        let tables = baked::MESH.mesh().unwrap();
        assert!(std::ptr::eq(tables.springs(), &baked::SPRING_TABLE[..]));
        let mut built = runtime();
        let b = built.mesh();
        assert_eq!(tables.rest_positions(), b.rest_positions());
        assert_eq!(tables.masses(), b.masses());
        assert_eq!(tables.inverse_masses(), b.inverse_masses());
        assert_eq!(tables.springs(), b.springs());
        assert_eq!(tables.tetrahedra(), b.tetrahedra());
        let mut state: Box<State<{ baked::NODES }>> = Box::default();
        state.reset(&tables).unwrap();
        let mut loads: Loads<0> = Loads::new();
        let g = springmesh::Vec3::new(0.0, 0.0, -9.81);
        loads.set_gravity(g).unwrap();
        built.set_gravity(g).unwrap();
        let mut pa: Box<Pbd<{ baked::NODES }>> = Box::default();
        let mut pb: Box<Pbd<{ baked::NODES }>> = Box::default();
        for _ in 0..50 {
            PositionVerlet
                .step(&tables, &loads, &mut state, 2.0e-4)
                .unwrap();
            built.step(&mut PositionVerlet, 2.0e-4).unwrap();
            pa.step(&tables, &loads, &mut state, 2.0e-4).unwrap();
            built.step(&mut *pb, 2.0e-4).unwrap();
        }
        assert_eq!(
            springmesh_host_tests::state_hash(&*state),
            springmesh_host_tests::state_hash(built.state())
        );
        assert!(state.max_displacement(&tables) > 0.0);
    }

    #[test]
    fn import_baked_file_is_what_the_baker_writes_now() {
        let committed = std::fs::read_to_string(baked_file("lobe_baked.rs")).unwrap();
        let fresh = bake::source(&runtime_as_bake_model(), "").unwrap();
        let tables = |s: &str| {
            s.lines()
                .filter(|l| !l.starts_with("//"))
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert!(
            tables(&committed) == tables(&fresh),
            "scenarios/data/lobe_baked.rs is stale: rerun the bake command in its first line"
        );
    }

    /// The coarse lobe of the haptic scenario, rebaked from its TetGen files with the rule in
    /// its first line, gives the committed tables.
    #[test]
    fn import_coarse_baked_file_is_what_the_baker_writes_now() {
        let committed = std::fs::read_to_string(baked_file("lobe_coarse_baked.rs")).unwrap();
        let mesh = import::read_tetgen(
            &data("lobe_coarse.1.node"),
            &data("lobe_coarse.1.ele"),
            Limits::default(),
        )
        .unwrap();
        let pins = bake::Pins {
            z_below: -0.008,
            ..bake::Pins::NONE
        };
        let model = bake::build(
            &import::reverse_cuthill_mckee(&mesh),
            &Material::LIVER,
            &pins,
        );
        let fresh = bake::source(&model.unwrap(), "").unwrap();
        let tables = |s: &str| {
            s.lines()
                .filter(|l| !l.starts_with("//"))
                .collect::<Vec<_>>()
                .join("\n")
        };
        assert!(committed
            .lines()
            .next()
            .unwrap()
            .contains("--pin-z-below -0.008 "));
        assert!(
            tables(&committed) == tables(&fresh),
            "scenarios/data/lobe_coarse_baked.rs is stale: rerun the bake command in its first line"
        );
    }

    fn runtime_as_bake_model() -> Box<bake::BakeModel> {
        bake::build(
            &import::reverse_cuthill_mckee(&sample()),
            &Material::LIVER,
            &bake::Pins {
                x_below: -0.02,
                ..bake::Pins::NONE
            },
        )
        .unwrap()
    }
}

#[test]
fn import_baked_tables_are_refused_when_wrong() {
    let mut springs = baked::SPRING_TABLE.to_vec();
    springs[7] = springmesh::Spring::new(3, 3, 0.01, 1.0, 0.0);
    let bad = springmesh::mesh::BakedMesh {
        springs: &springs,
        ..baked::MESH
    };
    assert_eq!(bad.mesh().err(), Some(springmesh::Error::DegenerateSpring));
    let short = springmesh::mesh::BakedMesh {
        masses: &baked::MASSES[..10],
        ..baked::MESH
    };
    assert_eq!(
        short.mesh().err(),
        Some(springmesh::Error::OutOfRange(springmesh::Param::Dimension))
    );
    let mut inverse = baked::INVERSE_MASSES.to_vec();
    inverse[5] = f32::INFINITY;
    let infinite = springmesh::mesh::BakedMesh {
        inverse_masses: &inverse,
        ..baked::MESH
    };
    assert_eq!(
        infinite.mesh().err(),
        Some(springmesh::Error::NonFinite(springmesh::Param::Mass))
    );
    // Volume terms: one a tetrahedron, or none; none negative.
    let few = [springmesh::volume::VolumeTerm::new(100.0, 0.0); 3];
    let wrong_length = springmesh::mesh::BakedMesh {
        volume_terms: &few,
        ..baked::MESH
    };
    assert_eq!(
        wrong_length.mesh().err(),
        Some(springmesh::Error::OutOfRange(springmesh::Param::Dimension))
    );
    let mut terms =
        vec![springmesh::volume::VolumeTerm::new(100.0, 0.02); baked::MESH.tetrahedra.len()];
    assert!(springmesh::mesh::BakedMesh {
        volume_terms: &terms,
        ..baked::MESH
    }
    .mesh()
    .is_ok_and(|m| m.has_volume_terms()));
    terms[4].stiffness = -1.0;
    let negative = springmesh::mesh::BakedMesh {
        volume_terms: &terms,
        ..baked::MESH
    };
    assert_eq!(
        negative.mesh().err(),
        Some(springmesh::Error::Negative(springmesh::Param::Stiffness))
    );
    // Too big for a small state or buffer: refused, nothing written.
    let tables = baked::MESH.mesh().unwrap();
    let mut small: Box<State<100>> = Box::default();
    assert_eq!(
        small.reset(&tables),
        Err(springmesh::Error::CapacityExceeded(
            springmesh::Capacity::Nodes
        ))
    );
    assert_eq!(small.node_count(), 0);
    let mut buffer: Box<springmesh::mesh::MeshBuffer<100, 100>> = Box::default();
    assert_eq!(
        buffer.copy_from(&tables),
        Err(springmesh::Error::CapacityExceeded(
            springmesh::Capacity::Nodes
        ))
    );
    assert_eq!(buffer.node_count(), 0);
}

/// The baked lobe's boundary is lent by its mesh: closed, wound outward, one neighbour an
/// edge, as many triangles as the file says.
#[test]
fn import_baked_boundary_is_closed_and_outward() {
    let mesh = baked::MESH.mesh().unwrap();
    let boundary =
        springmesh::contact::Boundary::new(&baked::BOUNDARY, &baked::BOUNDARY_NEIGHBOURS, &mesh)
            .unwrap();
    assert_eq!(boundary.len(), baked::TRIANGLES);
    // A closed surface of triangles: Euler's V - E + F = 2 for a sphere-like lobe.
    let mut nodes: Vec<u16> = baked::BOUNDARY.iter().flatten().copied().collect();
    nodes.sort_unstable();
    nodes.dedup();
    let (v, f) = (nodes.len() as i64, baked::TRIANGLES as i64);
    assert_eq!(v - 3 * f / 2 + f, 2, "{v} boundary nodes, {f} triangles");
}
