#!/usr/bin/env bash
# The two rates as two RTIC tasks (src/bin/two_rate.rs) under QEMU, run by check.sh: the
# device's loop at 1 kHz on the last local model, the mesh preempted by it. The schedule's
# hash is the host's, no device tick is late, and a mesh step made to take three periods
# leaves two without a new model; the image and its RAM fit the chip.
set -euo pipefail
cd "$(dirname "$0")"
golden=../../host-tests/golden/hashes.txt
source sizes.sh
out=$(timeout 600 cargo qemu -q --bin two_rate | tr -d '\r')
echo "$out" | grep -v '^hash '
echo "$out" | grep -q '^done, 0 failures$'
echo "$out" | grep -q '^two_rate pipelined: 10000 device ticks at 1 kHz, 0 late, .* 0 periods without a new model, .* 0 errors;' || {
  echo "the two-task loop ran a device tick late, a mesh step late, or failed" >&2
  exit 1
}
echo "$out" | grep -q '^two_rate overrun: 10000 device ticks at 1 kHz, 0 late, .* 2 periods without a new model, .* 0 errors;' || {
  echo "the two-task loop with a stalled mesh step ran a device tick late or failed" >&2
  exit 1
}
if ! diff <(echo "$out" | grep '^hash ') <(grep -E '^hash stiff pipelined ' "$golden"); then
  echo "the two-task loop's hash differs from $golden" >&2
  exit 1
fi
echo "two-task loop hash equals the host's (stiff pipelined)"
elf=${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/two_rate
read -r flash statics < <(sizes "$elf")
stack=$(echo "$out" | sed -n 's/.*peak stack \([0-9]*\) B.*$/\1/p')
echo "two-task loop: flash $flash B of 1048576; RAM $statics B of statics + $stack B of peak stack = $((statics + stack)) B of 131072"
[ $((statics + stack)) -le 131072 ] || { echo "the two-task loop's statics and stack exceed the chip's 128 KiB" >&2; exit 1; }
# The mesh task's own instructions as a 168 MHz M4F's cycles at its best, one an instruction.
mesh=$(echo "$out" | sed -n 's/^two_rate pipelined: .*mesh steps of [0-9]* ms (\([0-9]*\) QEMU instructions.*$/\1/p')
awk -v n="$mesh" 'BEGIN { ms = n / 168000; printf "the mesh task on a 168 MHz M4F at one instruction a cycle: %.1f ms a step, %d Hz at most\n", ms, int(1000 / ms) }'
