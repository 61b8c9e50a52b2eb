#!/usr/bin/env bash
# The organ example and its firmware twin: both baked copies of the organ are what the baker
# writes from examples/organ/organ.msh now; the host example and the STM32F405 firmware under
# QEMU print the same force-depth lines; the firmware's worst tick in instructions against
# QEMU's budget of 62,500 a millisecond (the counting plugin, on every call of its `tick`).
#   bash .ci/organ.sh        (PLUGIN=path/libmarker.so to use a built one)
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cargo build -q --release -p springmesh-bake
bake=$PWD/target/release/bake
(cd examples/organ && "$bake" --gmsh organ.msh --scale 0.001 --material liver --pin-group held --out "$tmp/organ.rs" >/dev/null)
# The header names the file the bake wrote: the committed copies were written as organ.rs.
sed -i "s#--out $tmp/organ.rs#--out organ.rs#" "$tmp/organ.rs"
for copy in examples/organ/organ.rs examples/stm32f405-organ/src/organ.rs; do
  cmp -s "$tmp/organ.rs" "$copy" || { echo "$copy is not what the baker writes now" >&2; exit 1; }
done
echo "the organ's two baked copies are what the baker writes from examples/organ/organ.msh"
# The README's listing of the example is the example's own code.
python3 - <<'PY'
import pathlib, sys
readme = pathlib.Path("README.md").read_text()
listing = readme.split("```rust ignore\n", 1)[1].split("\n```", 1)[0]
if listing not in pathlib.Path("examples/organ/main.rs").read_text():
    sys.exit("README.md's organ listing is not examples/organ/main.rs's code")
print(f"README.md's organ listing ({len(listing.splitlines())} lines) is examples/organ/main.rs's code")
PY
cargo run -q --release --example organ > "$tmp/host.txt"
plugin=${PLUGIN:-$(bash host-tests/tools/qemu-insn-count/build.sh "$PWD/target/plugin" | tail -1)}
cd examples/stm32f405-organ
cargo build -q --release --config .cargo/qemu.toml
elf=${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/springmesh-stm32f405-organ
tick=$(arm-none-eabi-nm -C "$elf" | awk '$3=="springmesh_stm32f405_organ::tick"{print $1}')
read -r lo size < <(arm-none-eabi-nm -C -S "$elf" | awk '$4=="springmesh_stm32f405_organ::__cortex_m_rt_main"{print $1, $2}')
hi=$(printf '%x' $((16#$lo + 16#$size)))
timeout 600 qemu-system-arm -machine netduinoplus2 -nographic \
  -semihosting-config enable=on,target=native -icount shift=4,sleep=off \
  -plugin "$plugin,start=0x$tick,end=0x$lo:0x$hi,out=$tmp/ticks.hits" \
  -kernel "$elf" | tr -d '\r' > "$tmp/firmware.txt"
grep -qx "done, 0 failures" "$tmp/firmware.txt"
diff <(grep -E '^(organ|tip)' "$tmp/host.txt") <(grep -E '^(organ|tip)' "$tmp/firmware.txt")
echo "host and STM32F405 (QEMU) print the same $(grep -c '^tip' "$tmp/host.txt") force-depth lines, bit for bit"
grep -E '^(organ|tip|[0-9]+ ticks)' "$tmp/firmware.txt"
awk '/^region/{n++; if ($3 > w) w = $3} END{printf "worst tick %d instructions over %d ticks: %.1f%% of QEMU'"'"'s 62,500 a millisecond\n", w, n, 100 * w / 62500}' "$tmp/ticks.hits"
