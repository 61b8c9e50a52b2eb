//! With the `c-step` feature, compiles the plain C loops (`c/step.c`) that the host bench times
//! and the firmware counts beside the kernel's. Neither contracts multiply-adds, so that their
//! bits are the kernel's, which both check.

fn main() {
    #[cfg(feature = "c-step")]
    c_step();
}

#[cfg(feature = "c-step")]
fn c_step() {
    println!("cargo:rerun-if-changed=c/step.c");
    println!("cargo:rerun-if-env-changed=CARGO_ENCODED_RUSTFLAGS");
    println!("cargo:rerun-if-env-changed=SPRINGMESH_C_NATIVE");
    let target = std::env::var("TARGET").unwrap_or_default();
    let mut build = cc::Build::new();
    build
        .file("c/step.c")
        .opt_level(3)
        .flag("-ffp-contract=off")
        .flag("-fno-math-errno");
    let mut flags = String::from("-O3 -ffp-contract=off -fno-math-errno");
    if target.starts_with("thumbv7em") {
        let m4f = [
            "-mcpu=cortex-m4",
            "-mfpu=fpv4-sp-d16",
            "-mfloat-abi=hard",
            "-mthumb",
        ];
        build
            .compiler("arm-none-eabi-gcc")
            .archiver("arm-none-eabi-ar");
        for f in m4f {
            build.flag(f);
            flags.push(' ');
            flags.push_str(f);
        }
        flags.insert_str(0, "arm-none-eabi-gcc ");
    } else {
        flags.insert_str(0, "gcc ");
        // The same instruction set as the Rust code it is compared with, unless
        // SPRINGMESH_C_NATIVE=1 asks for the C alone built for this machine's CPU.
        let rustflags = std::env::var("CARGO_ENCODED_RUSTFLAGS").unwrap_or_default();
        if rustflags.contains("target-cpu=native")
            || std::env::var_os("SPRINGMESH_C_NATIVE").is_some()
        {
            build.flag("-march=native");
            flags.push_str(" -march=native");
        }
    }
    // The bench prints the flags beside its figures.
    println!("cargo:rustc-env=SPRINGMESH_C_FLAGS={flags}");
    build.compile("springmesh_c_step");
}
