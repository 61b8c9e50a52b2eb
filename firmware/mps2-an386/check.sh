#!/usr/bin/env bash
# Firmware checks, run by .ci/run: the QEMU run's hashes equal the host's golden hashes, the
# panic-never build links, a deliberately reachable panic makes it fail, and the firmware
# links with no global allocator (it has none; the core names no alloc).
set -euo pipefail
cd "$(dirname "$0")"
# Scratch files stay here; the builds go to CARGO_TARGET_DIR when it is set.
mkdir -p target
golden=../../host-tests/golden/hashes.txt

echo "== firmware under QEMU (mps2-an386, Cortex-M4F)"
cargo build -q --release --bin springmesh-mps2-an386
out=$(timeout 600 cargo run -q --release --bin springmesh-mps2-an386)
echo "$out"
echo "$out" | grep -q '^done, 0 failures$'
if ! diff <(echo "$out" | grep '^hash ') <(grep -E '^hash (square|tet|volume|volume-undamped|lobe|contact|stiff) ' "$golden"); then
  echo "firmware hashes differ from $golden" >&2
  exit 1
fi
echo "firmware hashes equal the host's golden rows of its scenarios ($(echo "$out" | grep -c '^hash ') rows; the haptic rows are the STM32F405's, the fixed_ ones the micro:bit's)"
echo "$out" | grep '^instructions ' > target/instructions.txt

echo "== stack: every frame under 1 KiB, and the painted peaks reported"
python3 frames.py ${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/springmesh-mps2-an386 --top 3 --limit 1024
echo "$out" | grep -q '^stack step lobe position_verlet '
echo "no stack frame over 1024 bytes"

echo "== every integrator and probe starts as zero bits: their statics need no load image"
cargo build -q --release --bin size --features lobe
data=$(arm-none-eabi-size -A ${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/size | awk '$1==".data"{print $2}')
[ "$data" = 0 ] || { echo ".data holds $data bytes: a static of the kernel's types is not all zero" >&2; exit 1; }
echo ".data is empty with every integrator's static"

echo "== panic-never link check (release, fat LTO, every integrator)"
cargo build -q --release --features panic-never --bin springmesh-mps2-an386
echo "panic-never build links"
if cargo build -q --release --features panic-never,deliberate-panic --bin springmesh-mps2-an386 2>/dev/null; then
  echo "a deliberately reachable panic linked: the panic-never check proves nothing" >&2
  exit 1
fi
echo "with a deliberately reachable panic the panic-never build fails to link, as it must"

echo "== no allocator"
if grep -rnE 'global_allocator|extern crate alloc' src ../../src; then
  echo "an allocator or alloc appears" >&2
  exit 1
fi
echo "no global allocator and no alloc in the firmware or the core, and it links"
