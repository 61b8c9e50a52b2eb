//! Puts the memory map of the board the features name where cortex-m-rt's link.x finds it,
//! as `memory.x`.
use std::{env, fs, path::PathBuf};

fn main() {
    let board = if env::var_os("CARGO_FEATURE_AN505").is_some() {
        "an505"
    } else if env::var_os("CARGO_FEATURE_AN547").is_some() {
        "an547"
    } else {
        "an386"
    };
    let out = PathBuf::from(env::var_os("OUT_DIR").unwrap());
    fs::copy(format!("memory-{board}.x"), out.join("memory.x")).unwrap();
    println!("cargo:rustc-link-search={}", out.display());
    for f in [
        "memory-an386.x",
        "memory-an505.x",
        "memory-an547.x",
        "build.rs",
    ] {
        println!("cargo:rerun-if-changed={f}");
    }
}
