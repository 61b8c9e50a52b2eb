#!/usr/bin/env bash
# Each firmware example builds when copied out of the repository: copied to a temporary
# folder, its path dependencies pointed at this checkout's crates, and built as a user would,
# for the hardware (flip-link, and defmt where it has it) and, where it has one, for the
# emulator (`.cargo/qemu.toml`).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# One target folder for the four copies: they share most dependencies.
export CARGO_TARGET_DIR=$tmp/target
for crate in mps2-an386 mps-cores stm32f405 microbit; do
  copy=$tmp/$crate
  mkdir -p "$copy"
  (cd "examples/$crate" && git ls-files | tar -cf - -T -) | tar -xf - -C "$copy"
  # The repo's crates as path dependencies: `../../` was this repository.
  sed -i "s#path = \"\.\./\.\.#path = \"$repo#g" "$copy/Cargo.toml"
  if grep -n '\.\./\.\.' "$copy"/Cargo.toml "$copy"/build.rs $(cd "$copy" && find src -name '*.rs' | sed "s#^#$copy/#"); then
    echo "$crate refers to the repository outside its folder" >&2
    exit 1
  fi
  (
    cd "$copy"
    cargo build -q --release --locked
    if [ -f .cargo/qemu.toml ]; then
      cargo build -q --release --locked --config .cargo/qemu.toml
    fi
    if grep -q '^defmt = ' Cargo.toml; then
      cargo build -q --release --locked --features defmt
    fi
  )
  echo "$crate builds when copied out of the repository ($(find "$copy" -type f | wc -l) files)"
done
