#!/usr/bin/env bash
# Counts one step of each fixed-point integrator on the four timing meshes under QEMU's
# microbit (Cortex-M0), instruction by instruction (the plugin in host-tests/tools/qemu-insn-count,
# built on first use), fits `a springs + b nodes + c`, and writes reports/instructions.md.
#   bash firmware/microbit/count.sh        (PLUGIN=path/libmarker.so to use a built one)
set -euo pipefail
cd "$(dirname "$0")"
plugin=${PLUGIN:-$(bash ../../host-tests/tools/qemu-insn-count/build.sh "$PWD/target/plugin" | tail -1)}
elf=${CARGO_TARGET_DIR:-target}/thumbv6m-none-eabi/release/springmesh-microbit
mkdir -p reports target/counts
cargo build -q --release --config .cargo/qemu.toml
begin=$(arm-none-eabi-nm "$elf" | awk '$3=="count_begin"{print $1}')
end=$(arm-none-eabi-nm "$elf" | awk '$3=="count_end"{print $1}')
timeout 600 qemu-system-arm -machine microbit -nographic -semihosting-config enable=on,target=native \
  -plugin "$plugin,mark=0x$begin,mark=0x$end,out=target/counts/m0.hits" -kernel "$elf" |
  tr -d '\r' > target/counts/m0.out
grep -q '^done, 0 failures$' target/counts/m0.out
python3 ../mps-cores/pair.py target/counts/m0.out target/counts/m0.hits > target/counts/m0.txt
{
  echo "| mesh | nodes | springs | springs a node |"
  echo "|---|---:|---:|---:|"
  awk '$2=="mesh" && /semi_implicit_euler/ {printf "| %s | %s | %s | %.2f |\n", $3, $5, $7, $7 / $5}' target/counts/m0.txt
  echo
  python3 ../mps2-an386/fit.py target/counts/m0.txt --markdown
  echo
  awk '$2=="mesh" {d=$9-$11; if (d<0) d=-d; if (d>m) m=d} END {printf "Each step counted after 3 and after 13 steps: the two counts differ by at most %d instructions.\n", m}' target/counts/m0.txt
  echo
  awk '$2=="haptic" {printf "A haptic tick on the %s-node box (the mirror the f32 probe reads, its tick in software floating point, the loads, a position Verlet step): %s instructions.\n", $5, $9}' target/counts/m0.txt
} > reports/instructions.md
cat reports/instructions.md
python3 - <<'PY'
import pathlib, re
readme = pathlib.Path("../../docs/fixed-point.md")
text = readme.read_text()
body = pathlib.Path("reports/instructions.md").read_text()
text = re.sub(r"(<!-- microbit-report -->\n).*?(<!-- /microbit-report -->)",
              lambda m: m.group(1) + body + m.group(2), text, flags=re.S)
readme.write_text(text)
PY
