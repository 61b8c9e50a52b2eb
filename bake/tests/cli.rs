//! The baker's command line: `--help`, a bad argument as one readable error and exit 1, and
//! a refused bake that writes nothing.

use std::process::Command;

fn run(bin: &str, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(bin).args(args).output().expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn cli_bake_takes_help_and_refuses_a_bad_argument() {
    let bin = env!("CARGO_BIN_EXE_bake");
    let (code, stdout, _) = run(bin, &["--help"]);
    assert_eq!(code, 0, "bake --help");
    assert!(stdout.contains("Usage:"), "bake --help: {stdout}");
    let (code, _, stderr) = run(bin, &["--no-such-flag"]);
    assert_eq!(code, 1, "bake --no-such-flag: {stderr}");
    assert!(stderr.contains("--no-such-flag"), "{stderr}");
}

/// The repository's sample meshes, beside the host tests that use them too.
fn data(name: &str) -> String {
    format!("{}/../host-tests/data/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// A file in the temporary folder for a test's bake, named for it, not there yet.
fn out_file(name: &str) -> std::path::PathBuf {
    let out = std::env::temp_dir().join(format!("springmesh-{name}-{}.rs", std::process::id()));
    let _ = std::fs::remove_file(&out);
    out
}

/// `bake --tetgen` of the coarse lobe with `flags`, written to `out`: (exit code, stdout,
/// stderr).
fn bake_lobe(flags: &[&str], out: &std::path::Path) -> (i32, String, String) {
    let lobe = data("lobe_coarse.1");
    let mut args = vec!["--tetgen", &lobe];
    args.extend_from_slice(flags);
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    run(env!("CARGO_BIN_EXE_bake"), &args)
}

#[test]
fn cli_bake_refuses_an_unknown_material_by_listing_the_presets_and_writes_nothing() {
    let out = out_file("cli");
    let (code, _, stderr) = bake_lobe(&["--material", "kidney"], &out);
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("liver") && stderr.contains("gallbladder"),
        "{stderr}"
    );
    assert!(!out.exists());
}

/// Every node pinned: nothing would move, refused in one line with nothing written (issue
/// 33; it was baked, with a "1000000.0 us" safe step).
#[test]
fn safety_bake_refuses_a_mesh_pinned_everywhere() {
    let out = out_file("pinned");
    let (code, stdout, stderr) = bake_lobe(&["--material", "liver", "--pin-z-below", "1"], &out);
    assert_eq!(code, 1, "{stdout}");
    assert!(
        stderr.contains("every one of the 139 nodes is pinned"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(!out.exists());
    assert!(!out.with_extension("rs.part").exists());
}

/// No node pinned: baked, with a warning that the body is free.
#[test]
fn safety_bake_warns_of_a_mesh_with_no_pin() {
    let out = out_file("free");
    let (code, stdout, stderr) = bake_lobe(&["--material", "liver"], &out);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains(" 0 pinned"), "{stdout}");
    assert!(stderr.contains("warning: no node is pinned"), "{stderr}");
    assert!(out.exists());
    let _ = std::fs::remove_file(&out);
}

/// A body 68 m across (the coarse lobe's file read as if in mm, scaled by 1000) is refused
/// with the hint, and nothing is written; `--force` bakes it.
#[test]
fn cli_bake_refuses_a_body_over_a_metre_unless_forced() {
    let out = out_file("big");
    let big = ["--material", "liver", "--scale", "1000"];
    let (code, _, stderr) = bake_lobe(&big, &out);
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("67.6770 x 48.7460 x 32.0000 m"), "{stderr}");
    assert!(
        stderr.contains("--scale 0.001") && stderr.contains("--force"),
        "{stderr}"
    );
    assert!(!out.exists());
    let (code, stdout, stderr) = bake_lobe(&[&big[..], &["--force"]].concat(), &out);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("bounding box 67.6770 x 48.7460 x 32.0000 m"),
        "{stdout}"
    );
    assert!(out.exists());
    let _ = std::fs::remove_file(&out);
}

/// What a bake prints of the body: its box, its mass and its stable step; and a pin by y.
#[test]
fn cli_bake_prints_the_body_and_pins_by_y() {
    let out = out_file("y");
    let (code, stdout, stderr) =
        bake_lobe(&["--material", "liver", "--pin-y-below", "-0.02"], &out);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("bounding box 0.0677 x 0.0487 x 0.0320 m")
            && stdout.contains("mass 0.0602 kg"),
        "{stdout}"
    );
    assert!(stdout.contains("stable position Verlet step "), "{stdout}");
    let pinned = pinned_count(&stdout);
    assert!(pinned > 0 && pinned < 139, "{stdout}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("nodes with y < -0.02 m pinned"),
        "{}",
        &text[..400]
    );
    let _ = std::fs::remove_file(&out);
}

/// A scale that is not a positive number is refused by name, and nothing is written.
#[test]
fn cli_bake_refuses_a_scale_of_zero() {
    let out = out_file("zero");
    let (code, _, stderr) = bake_lobe(&["--material", "liver", "--scale", "0"], &out);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("--scale 0"), "{stderr}");
    assert!(!out.exists());
}

/// The cube of five tetrahedra (1 cm) of the import tests, with a Physical Surface "fixed"
/// (one triangle of its bottom face: nodes 10, 11 and 12, not 13) and a Physical Volume
/// "body", named in `$PhysicalNames` and tied to their entities in `$Entities`.
const GROUPS_MSH: &str = "$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
2 1 \"fixed\"
3 2 \"body\"
$EndPhysicalNames
$Entities
0 0 1 1
1 0 0 0 0.01 0.01 0 1 1 0
1 0 0 0 0.01 0.01 0.01 1 2 1 1
$EndEntities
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
3 1 0 4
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

/// [`GROUPS_MSH`] written to the temporary folder.
fn groups_file() -> std::path::PathBuf {
    let file = std::env::temp_dir().join(format!("springmesh-groups-{}.msh", std::process::id()));
    std::fs::write(&file, GROUPS_MSH).unwrap();
    file
}

/// `bake --gmsh MSH --material liver --pin-group GROUP --out OUT`.
fn bake_group(msh: &std::path::Path, group: &str, out: &std::path::Path) -> (i32, String, String) {
    let (msh, out) = (msh.to_str().unwrap(), out.to_str().unwrap());
    let args = [
        "--gmsh",
        msh,
        "--material",
        "liver",
        "--pin-group",
        group,
        "--out",
        out,
    ];
    run(env!("CARGO_BIN_EXE_bake"), &args)
}

/// The pinned count of a bake's first line: `N nodes, S springs, T tetrahedra, P pinned, ...`.
fn pinned_count(stdout: &str) -> usize {
    stdout
        .split(" pinned")
        .next()
        .and_then(|s| s.rsplit(", ").next())
        .and_then(|n| n.parse().ok())
        .expect("a pinned count")
}

/// Pinning by physical group, by name and by tag: the group's three nodes, and only those
/// (the fourth node of the bottom face, at z = 0 too, stays free).
#[test]
fn cli_bake_pins_a_gmsh_physical_group_by_name_or_tag() {
    let msh = groups_file();
    let groups = springmesh_bake::import::read_gmsh_groups(&msh).unwrap();
    let names: Vec<String> = groups.iter().map(|g| g.to_string()).collect();
    assert_eq!(names, ["\"fixed\" (surface 1)", "\"body\" (volume 2)"]);
    assert_eq!(
        groups[0].nodes,
        [[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.0, 0.01, 0.0]]
    );
    assert_eq!(groups[1].nodes.len(), 8);
    for want in ["fixed", "1"] {
        let out = out_file(&format!("group-{want}"));
        let (code, stdout, stderr) = bake_group(&msh, want, &out);
        assert_eq!(code, 0, "{stderr}");
        assert_eq!(pinned_count(&stdout), 3, "{stdout}");
        let text = std::fs::read_to_string(&out).unwrap();
        assert!(
            text.contains(&format!("; nodes in physical group {want:?} pinned.")),
            "{}",
            &text[..400]
        );
        let _ = std::fs::remove_file(&out);
    }
    let mesh = springmesh_bake::import::read_gmsh(&msh, Default::default()).unwrap();
    let pins = springmesh_bake::bake::Pins {
        at: groups[0].nodes.clone(),
        ..springmesh_bake::bake::Pins::NONE
    };
    let model = springmesh_bake::bake::build(&mesh, &springmesh::Material::LIVER, &pins).unwrap();
    let pinned: Vec<[f32; 3]> = (0..model.node_count() as u16)
        .filter(|&i| model.is_pinned(i))
        .map(|i| model.rest_positions()[i as usize].into())
        .collect();
    assert_eq!(pinned, groups[0].nodes);
    let _ = std::fs::remove_file(&msh);
}

/// A group the file does not have: one line that lists the groups it has, exit 1, nothing
/// written.
#[test]
fn cli_bake_refuses_an_unknown_physical_group_by_listing_the_groups() {
    let msh = groups_file();
    let out = out_file("group-none");
    let (code, stdout, stderr) = bake_group(&msh, "clamp", &out);
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("--pin-group \"clamp\"")
            && stderr.contains("\"fixed\" (surface 1), \"body\" (volume 2)"),
        "{stderr}"
    );
    assert!(!out.exists());
    let _ = std::fs::remove_file(&msh);
    let (code, _, stderr) = bake_lobe(&["--material", "liver", "--pin-group", "fixed"], &out);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("--pin-group needs --gmsh"), "{stderr}");
    assert!(!out.exists());
}

/// Bad gmsh files at the command line: a truncated one, a bad number, a gmsh 2.2 file, a
/// second-order mesh and a file of surface elements alone. Each is one line that says what is
/// wrong, exit 1, and no output file.
#[test]
fn cli_bake_refuses_bad_gmsh_files_in_one_line_and_writes_nothing() {
    let elements = |body: &str| {
        let start = GROUPS_MSH.find("$Elements\n").unwrap() + "$Elements\n".len();
        let end = GROUPS_MSH.find("$EndElements").unwrap();
        format!("{}{body}{}", &GROUPS_MSH[..start], &GROUPS_MSH[end..])
    };
    let cut = GROUPS_MSH.find("4 14 17 16 12").unwrap() + 4;
    let cases = [
        ("truncated", GROUPS_MSH[..cut].to_string(), "element"),
        (
            "number",
            GROUPS_MSH.replace("0.01 0 0\n", "0.01 x 0\n"),
            "not a gmsh 4.1 mesh",
        ),
        (
            "old",
            GROUPS_MSH.replace("4.1 0 8", "2.2 0 8"),
            "not a gmsh 4.1 mesh",
        ),
        (
            "tet10",
            elements("1 1 1 1\n3 1 11 1\n2 10 11 12 14 13 15 16 17 10 11\n"),
            "1 Tet10 elements (higher-order tetrahedra: mesh with -order 1)",
        ),
        (
            "surface",
            elements("1 1 1 1\n2 1 2 1\n1 10 11 12\n"),
            "no tetrahedra",
        ),
    ];
    for (name, text, says) in cases {
        let msh =
            std::env::temp_dir().join(format!("springmesh-{name}-{}.msh", std::process::id()));
        std::fs::write(&msh, text).unwrap();
        let out = out_file(&format!("gmsh-{name}"));
        let (code, stdout, stderr) = run(
            env!("CARGO_BIN_EXE_bake"),
            &[
                "--gmsh",
                msh.to_str().unwrap(),
                "--material",
                "liver",
                "--out",
                out.to_str().unwrap(),
            ],
        );
        let _ = std::fs::remove_file(&msh);
        assert_eq!(code, 1, "{name}: {stdout}{stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{name}: {stderr}");
        assert!(stderr.contains(says), "{name}: {stderr}");
        assert!(
            !out.exists() && !out.with_extension("rs.part").exists(),
            "{name}"
        );
    }
}

/// `--rate`: the coarse lobe at 1 kHz (the default) fits, and the bake prints its coupling
/// ceiling and the `Probe<G>` its surface needs; at 30 kPa it cannot run at 1 kHz, and the
/// bake warns, naming the levers, and still writes the file (issue 36).
#[test]
fn cli_bake_says_whether_the_mesh_runs_at_the_rate() {
    let out = out_file("rate");
    let (code, stdout, stderr) =
        bake_lobe(&["--material", "liver", "--pin-z-below", "-0.008"], &out);
    assert_eq!(code, 0, "{stderr}");
    let line = stdout
        .lines()
        .find(|l| l.starts_with("at 1000 Hz"))
        .unwrap_or_else(|| panic!("{stdout}"));
    assert!(
        line.contains("declare Probe<") && line.contains("N/m"),
        "{line}"
    );
    assert!(!stderr.contains("cannot run"), "{stderr}");
    let (code, stdout, stderr) = bake_lobe(
        &["--material", "30000,1060", "--pin-z-below", "-0.008"],
        &out,
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("coupling ceiling none"), "{stdout}");
    assert!(
        stderr.contains("warning: the mesh cannot run at 1000 Hz")
            && stderr.contains("a coarser mesh")
            && stderr.contains("a softer --material")
            && stderr.contains("ImplicitEuler"),
        "{stderr}"
    );
    let (code, _, stderr) = bake_lobe(&["--material", "liver", "--rate", "0"], &out);
    assert_eq!(code, 1, "{stderr}");
    assert!(stderr.contains("--rate 0"), "{stderr}");
    let _ = std::fs::remove_file(&out);
}

/// The header names the installed command (not one that works only in the repository), the
/// tables a firmware may leave unused allow dead code, and a missing file is named without a
/// line (issue 36).
#[test]
fn cli_bake_writes_a_header_that_works_anywhere_and_names_a_missing_file() {
    let out = out_file("header");
    let (code, _, stderr) = bake_lobe(&["--material", "liver", "--pin-z-below", "-0.008"], &out);
    assert_eq!(code, 0, "{stderr}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with("// Baked by `bake --tetgen "),
        "{}",
        &text[..200]
    );
    assert!(
        text.contains("; nodes with z < -0.008 m pinned."),
        "{}",
        &text[..400]
    );
    for table in [
        "pub const TRIANGLES:",
        "pub static BOUNDARY:",
        "pub static BOUNDARY_NEIGHBOURS:",
    ] {
        assert!(
            text.contains(&format!("#[allow(dead_code)]\n{table}")),
            "{table}"
        );
    }
    let _ = std::fs::remove_file(&out);
    let (code, _, stderr) = run(
        env!("CARGO_BIN_EXE_bake"),
        &[
            "--tetgen",
            "no-such-mesh",
            "--material",
            "liver",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.starts_with("bake: no-such-mesh.node: cannot read"),
        "{stderr}"
    );
    assert!(!out.exists());
}
