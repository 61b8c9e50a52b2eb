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
    // The same instruction set as the Rust code it is compared with.
    let rustflags = std::env::var("CARGO_ENCODED_RUSTFLAGS").unwrap_or_default();
    if rustflags.contains("target-cpu=native") {
        build.flag("-march=native");
    }
    build.compile("springmesh_c_step");
}
