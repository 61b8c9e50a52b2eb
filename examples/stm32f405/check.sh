#!/usr/bin/env bash
# The STM32F405 firmware under QEMU's netduinoplus2, run by .ci/run: its hashes equal the
# host's rows for the same scenarios, the 1 kHz haptic loop ran every tick on time, and the
# image fits the chip (the link fails otherwise; the figures are printed).
set -euo pipefail
cd "$(dirname "$0")"
golden=../../host-tests/golden/hashes.txt

cargo build -q --release
out=$(timeout 600 cargo run -q --release | tr -d '\r')
echo "$out" | grep -v '^hash '
echo "$out" | grep -q '^done, 0 failures$'
echo "$out" | grep -q ' 0 late, 0 errors'
if ! diff <(echo "$out" | grep '^hash ') <(grep -E '^hash (square|tet|contact) ' "$golden"); then
  echo "STM32F405 hashes differ from $golden" >&2
  exit 1
fi
echo "STM32F405 hashes equal the host's ($(echo "$out" | grep -c '^hash ') rows)"
read -r text rodata data bss < <(arm-none-eabi-size -A target/thumbv7em-none-eabihf/release/springmesh-stm32f405 |
  awk '$1==".text"{t=$2} $1==".rodata"{r=$2} $1==".data"{d=$2} $1==".bss"{b=$2} END{print t, r, d, b}')
echo "flash $((text + rodata + data)) B of 1048576, RAM $((data + bss)) B of 131072 (statics; the stack takes the rest)"
