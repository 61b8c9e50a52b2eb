#!/usr/bin/env bash
# The STM32F405 firmware under QEMU's netduinoplus2, run by .ci/run: its hashes equal the
# host's rows for the same scenarios, both haptic loops ran every tick without missing a
# period or an error, the image fits the chip with its peak stack (the link fails if the statics alone do
# not), and the defmt build links and runs to the same verdict.
set -euo pipefail
cd "$(dirname "$0")"
golden=../../host-tests/golden/hashes.txt
elf=${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/springmesh-stm32f405
source sizes.sh

# The emulator's build and runner (.cargo/qemu.toml); the hardware's are probe-rs and flip-link.
qemu=(--release --config .cargo/qemu.toml)
cargo build -q "${qemu[@]}"
out=$(timeout 600 cargo run -q "${qemu[@]}" | tr -d '\r')
echo "$out" | grep -v '^hash '
echo "$out" | grep -q '^done, 0 failures$'
[ "$(echo "$out" | grep -c ': 139 nodes 746 springs, 1000 ticks at 1 kHz, 0 periods missed, longest tick 0\.[0-9]* periods, 0 errors, ')" = 3 ] || {
  echo "a haptic loop missed a period, failed or ran short" >&2
  exit 1
}
if ! diff <(echo "$out" | grep '^hash ') <(grep -E '^hash (square|tet|contact|haptic|proxy|stiff) ' "$golden"); then
  echo "STM32F405 hashes differ from $golden" >&2
  exit 1
fi
echo "STM32F405 hashes equal the host's ($(echo "$out" | grep -c '^hash ') rows)"
read -r flash statics < <(sizes "$elf")
# The peak stack from the reset stack pointer, the largest of the golden scenarios' and the
# haptic loops' (main's frame and the exceptions' included).
stack=$(echo "$out" | sed -n 's/.*peak stack \([0-9]*\) B.*$/\1/p' | sort -n | tail -1)
echo "flash $flash B of 1048576 (every loadable section); RAM $statics B of statics + $stack B of peak stack from the reset stack pointer = $((statics + stack)) B of 131072"
[ $((statics + stack)) -le 131072 ] || { echo "statics and stack exceed the chip's 128 KiB" >&2; exit 1; }
# A static that does not start as zero bits is kept twice, in flash and copied to RAM: only
# the tick counter's word may (an Option<Mesh> whose None is not zero bits once put 8 KiB here).
data=$(arm-none-eabi-size -A "$elf" | awk '$1==".data"{print $2}')
[ "$data" -le 16 ] || { echo ".data holds $data B: a static starts with non-zero bits" >&2; exit 1; }
echo ".data holds $data B: the other statics start as zero bits"

# The hardware build as `cargo hw` makes it (flip-link, defmt, panic-probe), run under QEMU.
cargo build -q --release --features defmt
read -r flash statics < <(sizes "$elf")
timeout 600 cargo run -q --release --features defmt --config .cargo/qemu.toml \
  --config 'target.thumbv7em-none-eabihf.linker="flip-link"' > /dev/null
echo "defmt build (flip-link; RTT, its log needs a probe): runs to 0 failures, flash $flash B, statics $statics B"

# The RTIC 2 loop (src/bin/rtic.rs), its tick from SysTick under QEMU: the same hashes, no
# late tick.
out=$(timeout 600 cargo qemu -q --bin rtic | tr -d '\r')
echo "$out" | grep -v '^hash '
echo "$out" | grep -q '^done, 0 failures$'
[ "$(echo "$out" | grep -c '^rtic [a-z_ ]*: 1000 ticks at 1 kHz, 0 late, longest tick 0\.[0-9]* periods, 0 errors')" = 3 ] || {
  echo "an RTIC loop ran a tick late, failed or ran short" >&2
  exit 1
}
if ! diff <(echo "$out" | grep '^hash ') <(grep -E '^hash (haptic|proxy) ' "$golden"); then
  echo "the RTIC loop's hashes differ from $golden" >&2
  exit 1
fi
echo "RTIC loop hashes equal the host's ($(echo "$out" | grep -c '^hash ') rows)"

# The two rates as two RTIC tasks.
bash two_rate.sh
