#!/usr/bin/env bash
# Each firmware example (examples/*/ with a Cargo.toml) stands alone: copied to a temporary
# folder outside the repository, with nothing changed but its springmesh dependency, pointed at
# this checkout, it builds with a plain `cargo build --release` (for the chip: flip-link), and
# its own check.sh, run from the copy, runs it under QEMU to `0 failures`. The firmware that
# CI compares with the host's golden hashes (firmware/) is not an example: .ci/run checks it
# in place.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
n=0
for manifest in examples/*/Cargo.toml; do
  crate=$(basename "$(dirname "$manifest")")
  copy=$tmp/$crate
  mkdir -p "$copy"
  (cd "examples/$crate" && git ls-files | tar -cf - -T -) | tar -xf - -C "$copy"
  # The one line an engineer changes: springmesh's path, `../..` here, to the checkout.
  sed -i "s#^springmesh = { version = \"\([^\"]*\)\", path = \"\.\./\.\.\" }#springmesh = { version = \"\1\", path = \"$repo\" }#" "$copy/Cargo.toml"
  grep -q "^springmesh = { version = \"[^\"]*\", path = \"$repo\" }" "$copy/Cargo.toml" || {
    echo "$crate: no springmesh dependency of the form springmesh = { version = \"...\", path = \"../..\" }" >&2
    exit 1
  }
  if grep -n 'path = ' "$copy/Cargo.toml" | grep -v "^[0-9]*:springmesh = "; then
    echo "$crate depends on a path other than springmesh's" >&2
    exit 1
  fi
  if grep -rn '\.\./\.\.' "$copy" --include='*.rs' --include='*.sh' --include='*.toml' --include='*.x'; then
    echo "$crate refers to the repository outside its folder" >&2
    exit 1
  fi
  (
    cd "$copy"
    cargo build -q --release --locked
    bash check.sh | tail -n 1
  )
  echo "$crate stands alone: copied out ($(find "$copy" -path "$copy/target" -prune -o -type f -print | wc -l) files), built with cargo build --release, its check.sh passed there"
  n=$((n + 1))
done
[ "$n" -gt 0 ] || { echo "no firmware example found" >&2; exit 1; }
