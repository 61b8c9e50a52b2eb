#!/usr/bin/env bash
# The fixed-point kernel on the micro:bit's Cortex-M0 under QEMU, run by .ci/run: its hashes
# equal the host's fixed_ rows bit for bit, every step and the probe's 200 ticks succeed, and
# the image fits the chip, for QEMU and for the board (flip-link)
# (the link fails otherwise; flash and RAM with the painted peak stack are printed against the
# nRF51822's 256 KiB and 16 KiB).
set -euo pipefail
cd "$(dirname "$0")"
golden=../../host-tests/golden/hashes.txt
elf=${CARGO_TARGET_DIR:-target}/thumbv6m-none-eabi/release/springmesh-microbit

cargo build -q --release --config .cargo/qemu.toml
out=$(timeout 600 cargo run -q --release --config .cargo/qemu.toml | tr -d '\r')
echo "$out" | grep -v '^count '
echo "$out" | grep -q '^done, 0 failures$'
if ! diff <(echo "$out" | grep '^hash ') <(grep -E '^hash fixed_[a-z]+ ' "$golden"); then
  echo "micro:bit hashes differ from $golden" >&2
  exit 1
fi
echo "micro:bit hashes equal the host's ($(echo "$out" | grep -c '^hash ') fixed-point rows)"
read -r flash statics < <(arm-none-eabi-size -A "$elf" |
  awk '$1==".text"{t=$2} $1==".rodata"{r=$2} $1==".data"{d=$2} $1==".bss"{b=$2} END{print t + r + d, d + b}')
stack=$(echo "$out" | sed -n 's/^stack .* \([0-9]*\) bytes$/\1/p' | sort -n | tail -1)
echo "$out" | grep -q '^haptic: 200 ticks of 1 ms, '
echo "flash $flash B of 262144; RAM $statics B of statics + $stack B of peak stack = $((statics + stack)) B of 16384"
[ $((statics + stack)) -le 16384 ] || { echo "statics and stack exceed the chip's 16 KiB" >&2; exit 1; }
# The board's build (flip-link, `.cargo/config.toml`) links too.
cargo build -q --release
echo "the board's build (flip-link) links"
