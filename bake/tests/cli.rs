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

#[test]
fn cli_bake_refuses_an_unknown_material_by_listing_the_presets_and_writes_nothing() {
    let out = std::env::temp_dir().join(format!("springmesh-cli-{}.rs", std::process::id()));
    let _ = std::fs::remove_file(&out);
    let (code, _, stderr) = run(
        env!("CARGO_BIN_EXE_bake"),
        &[
            "--tetgen",
            &data("lobe_coarse.1"),
            "--material",
            "kidney",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 1, "{stderr}");
    assert!(
        stderr.contains("liver") && stderr.contains("gallbladder"),
        "{stderr}"
    );
    assert!(!out.exists());
}

/// Every node pinned: a rigid mesh, baked without a panic (its step is not timed).
#[test]
fn cli_bake_of_a_mesh_pinned_everywhere_does_not_panic() {
    let out = std::env::temp_dir().join(format!("springmesh-pinned-{}.rs", std::process::id()));
    let (code, stdout, stderr) = run(
        env!("CARGO_BIN_EXE_bake"),
        &[
            "--tetgen",
            &data("lobe_coarse.1"),
            "--material",
            "liver",
            "--pin-z-below",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("139 pinned"), "{stdout}");
    assert!(out.exists());
    assert!(!out.with_extension("rs.part").exists());
    let _ = std::fs::remove_file(&out);
}
