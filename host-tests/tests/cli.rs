//! The programs' command lines: `--help` works everywhere, a bad argument is one readable
//! error and exit 1, and a refused bake writes nothing.

use std::process::Command;

fn run(bin: &str, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(bin).args(args).output().expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const PROGRAMS: [&str; 5] = [
    env!("CARGO_BIN_EXE_golden"),
    env!("CARGO_BIN_EXE_state_timing"),
    env!("CARGO_BIN_EXE_bench_table"),
    env!("CARGO_BIN_EXE_bake"),
    env!("CARGO_BIN_EXE_reproduce"),
];

#[test]
fn cli_every_program_takes_help_and_refuses_a_bad_argument() {
    for bin in PROGRAMS {
        let (code, stdout, _) = run(bin, &["--help"]);
        assert_eq!(code, 0, "{bin} --help");
        assert!(stdout.contains("Usage:"), "{bin} --help: {stdout}");
        let (code, _, stderr) = run(bin, &["--no-such-flag"]);
        assert_eq!(code, 1, "{bin} --no-such-flag: {stderr}");
        assert!(stderr.contains("--no-such-flag"), "{bin}: {stderr}");
    }
}

fn data(name: &str) -> String {
    format!("{}/data/{name}", env!("CARGO_MANIFEST_DIR"))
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

/// `reproduce --out` naming a file, not a folder: one line, exit 1.
#[test]
fn cli_reproduce_into_a_file_is_one_line_and_exit_1() {
    let file = std::env::temp_dir().join(format!("springmesh-file-{}", std::process::id()));
    std::fs::write(&file, "").unwrap();
    let (code, _, stderr) = run(
        env!("CARGO_BIN_EXE_reproduce"),
        &["--out", file.to_str().unwrap()],
    );
    let _ = std::fs::remove_file(&file);
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("--out names a folder"), "{stderr}");
}
