#!/usr/bin/env bash
# Builds the firmware for the chip (flip-link) and for QEMU, runs it under QEMU's
# netduinoplus2 and checks what it printed: every tick within its period (QEMU's instruction
# budget: 62,500 a millisecond), no error, no force out of bounds, exit status 0. Needs
# nothing but this folder, the Rust target, flip-link and QEMU (README.md).
set -euo pipefail
cd "$(dirname "$0")"
cargo build -q --release
out=$(timeout 600 cargo qemu -q)
echo "$out"
grep -qx "1001 ticks at 1 kHz: 0 overran their period, 0 errors, 0 bad forces" <<<"$out"
grep -qx "done, 0 failures" <<<"$out"
echo "check: 0 failures under QEMU"
