//! Puts memory.x where cortex-m-rt's link.x finds it, and compiles the plain C loops the
//! firmware counts beside the kernel's (`host-tests/c/step.c`, the host bench's) with
//! arm-none-eabi-gcc -O3 for the Cortex-M4F, without contracting multiply-adds (so that its
//! bits are the kernel's, which the firmware checks).
use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").unwrap());
    fs::copy("memory.x", out.join("memory.x")).unwrap();
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=../../host-tests/c/step.c");
    cc::Build::new()
        .compiler("arm-none-eabi-gcc")
        .archiver("arm-none-eabi-ar")
        .file("../../host-tests/c/step.c")
        .opt_level(3)
        .flag("-mcpu=cortex-m4")
        .flag("-mfpu=fpv4-sp-d16")
        .flag("-mfloat-abi=hard")
        .flag("-mthumb")
        .flag("-ffp-contract=off")
        .flag("-fno-math-errno")
        .compile("springmesh_c_step");
}
