//! The host programs' command lines: `--help` works everywhere and a bad argument is one
//! readable error and exit 1 (the baker's are in `bake/tests/cli.rs`).

use std::process::Command;

fn run(bin: &str, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(bin).args(args).output().expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const PROGRAMS: [&str; 4] = [
    env!("CARGO_BIN_EXE_golden"),
    env!("CARGO_BIN_EXE_state_timing"),
    env!("CARGO_BIN_EXE_bench_table"),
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

/// `bench_table` with no criterion results: one line that says what to run, exit 1.
#[test]
fn cli_bench_table_without_results_is_one_line_and_exit_1() {
    let empty = std::env::temp_dir().join(format!("springmesh-criterion-{}", std::process::id()));
    std::fs::create_dir_all(&empty).unwrap();
    let (code, stdout, stderr) = run(
        env!("CARGO_BIN_EXE_bench_table"),
        &["--criterion", empty.to_str().unwrap()],
    );
    let _ = std::fs::remove_dir(&empty);
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("run cargo bench --bench step first"),
        "{stderr}"
    );
    assert!(stdout.is_empty(), "{stdout}");
}
