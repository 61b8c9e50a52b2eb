//! Turns the criterion results of `cargo bench --bench step` into the README's Markdown table
//! of ns per step and ns per spring per step (medians).
//!
//! `cargo bench --bench step && cargo run -p springmesh-host-tests --bin bench_table`

use std::fs;
use std::path::{Path, PathBuf};

const INTEGRATORS: [&str; 7] = [
    "explicit_euler",
    "semi_implicit_euler",
    "stormer_verlet",
    "position_verlet",
    "implicit_euler_2x20",
    "pbd_10",
    "xpbd_10",
];

/// `json[a][b]` as a number, from the file at `path`; NaN when missing.
fn number(path: &Path, a: &str, b: &str) -> f64 {
    fs::read_to_string(path)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v.get(a)?.get(b)?.as_f64())
        .unwrap_or(f64::NAN)
}

/// Turns the criterion results of `cargo bench --bench step` into the README's table.
#[derive(clap::Parser)]
struct Args {
    /// Criterion's output folder [default: CARGO_TARGET_DIR/criterion, or the repository's
    /// target/criterion].
    #[arg(long, value_name = "DIR")]
    criterion: Option<PathBuf>,
}

fn main() {
    let args: Args = springmesh_host_tests::parse_args();
    let criterion = args.criterion.unwrap_or_else(|| {
        std::env::var_os("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target"))
            .join("criterion")
    });
    let root = criterion.join("step");
    let mut sizes: Vec<u64> = fs::read_dir(root.join(INTEGRATORS[0]))
        .unwrap_or_else(|_| {
            eprintln!(
                "bench_table: no criterion results under {}: run cargo bench --bench step first",
                root.display()
            );
            std::process::exit(1)
        })
        .filter_map(|e| e.ok()?.file_name().to_str()?.parse().ok())
        .collect();
    sizes.sort();
    println!("| nodes | springs | {} |", INTEGRATORS.join(" | "));
    println!("|---:|---:|{}", "---:|".repeat(INTEGRATORS.len()));
    for n in sizes {
        let mut springs = 0.0;
        let cells: Vec<String> = INTEGRATORS
            .iter()
            .map(|name| {
                let dir = root.join(name).join(n.to_string()).join("new");
                springs = number(&dir.join("benchmark.json"), "throughput", "Elements");
                let ns = number(&dir.join("estimates.json"), "median", "point_estimate");
                format!("{:.1} us ({:.2} ns/spring)", ns / 1e3, ns / springs)
            })
            .collect();
        println!("| {n} | {springs} | {} |", cells.join(" | "));
    }
}
