//! Compiles the plain C loops that `benches/c_loop.rs` times the kernel against.

fn main() {
    println!("cargo:rerun-if-changed=c/step.c");
    println!("cargo:rerun-if-env-changed=CARGO_ENCODED_RUSTFLAGS");
    let mut build = cc::Build::new();
    build
        .file("c/step.c")
        .opt_level(3)
        .flag("-ffp-contract=off")
        .flag("-fno-math-errno");
    println!("cargo:rerun-if-env-changed=SPRINGMESH_C_NATIVE");
    let mut flags = String::from("gcc -O3 -ffp-contract=off -fno-math-errno");
    // The same instruction set as the Rust code it is compared with, unless
    // SPRINGMESH_C_NATIVE=1 asks for the C alone built for this machine's CPU.
    let rustflags = std::env::var("CARGO_ENCODED_RUSTFLAGS").unwrap_or_default();
    if rustflags.contains("target-cpu=native") || std::env::var_os("SPRINGMESH_C_NATIVE").is_some()
    {
        build.flag("-march=native");
        flags.push_str(" -march=native");
    }
    // The bench prints the flags beside its figures.
    println!("cargo:rustc-env=SPRINGMESH_C_FLAGS={flags}");
    build.compile("springmesh_c_step");
}
