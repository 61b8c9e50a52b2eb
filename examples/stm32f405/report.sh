#!/usr/bin/env bash
# Writes reports/stm32f405.md (flash and RAM against the chip's, peak stack, instructions and
# estimated cycles of every haptic tick) from the firmware's builds and a QEMU run with the
# instruction-counting plugin, and puts it, with examples/mps-cores' reports/cores.md if
# present, into the README between their markers.
#   bash examples/stm32f405/report.sh        (PLUGIN=path/libmarker.so to use a built one)
set -euo pipefail
cd "$(dirname "$0")"
plugin=${PLUGIN:-$(bash ../../host-tests/tools/qemu-insn-count/build.sh "$PWD/target/plugin" | tail -1)}
elf=target/thumbv7em-none-eabihf/release/springmesh-stm32f405
mkdir -p reports

sections() {
  arm-none-eabi-size -A "$elf" |
    awk '$1==".text"{t=$2} $1==".rodata"{r=$2} $1==".data"{d=$2} $1==".bss"{b=$2} END{print t, r, d, b}'
}

cargo build -q --release --features defmt
read -r dt dr dd db < <(sections)
cargo build -q --release
read -r text rodata data bss < <(sections)
begin=$(arm-none-eabi-nm "$elf" | awk '$3=="count_begin"{print $1}')
end=$(arm-none-eabi-nm "$elf" | awk '$3=="count_end"{print $1}')
step=$(arm-none-eabi-nm "$elf" | awk '$3=="count_split"{print $1}')
out=$(timeout 600 qemu-system-arm -machine netduinoplus2 -nographic \
  -semihosting-config enable=on,target=native -icount shift=4,sleep=off \
  -plugin "$plugin,mark=0x$begin,mark=0x$end,mark=0x$step,out=target/ticks.hits" -kernel "$elf" | tr -d '\r')
echo "$out" | grep -q '^done, 0 failures$'
stack=$(echo "$out" | sed -n 's/.*peak stack \([0-9]*\) B$/\1/p' | sort -n | tail -1)
{
  echo "| part | where | bytes | of the chip's |"
  echo "|---|---|---:|---:|"
  echo "| code and constants, the coarse lobe's tables among them (\`.text\` + \`.rodata\`) | flash | $((text + rodata)) | |"
  echo "| initial values of statics (\`.data\`) | flash, copied to RAM | $data | |"
  echo "| flash, USART build | flash | $((text + rodata + data)) | $(awk "BEGIN{printf \"%.1f%%\", 100 * $((text + rodata + data)) / 1048576}") of 1 MiB |"
  echo "| flash, defmt build | flash | $((dt + dr + dd)) | $(awk "BEGIN{printf \"%.1f%%\", 100 * $((dt + dr + dd)) / 1048576}") of 1 MiB |"
  echo "| statics: golden scenarios, haptic state, probe, kept lengths (\`.data\` + \`.bss\`) | RAM | $((data + bss)) | |"
  echo "| peak stack of the haptic loop, SysTick's frames included (painted) | RAM | $stack | |"
  echo "| RAM used, USART build | RAM | $((data + bss + stack)) | $(awk "BEGIN{printf \"%.1f%%\", 100 * $((data + bss + stack)) / 131072}") of 128 KiB |"
  echo
  echo "Of the statics, the haptic loop's own (state, gravity, probe, both integrators and the kept"
  ticker=$(arm-none-eabi-nm -S -C "$elf" | awk '/ springmesh_stm32f405::ticker::TICKER$/ {print $2}')
  echo "inverse lengths of the refined one) are $((16#$ticker)) bytes; the rest is the golden scenarios' storage."
  echo
  python3 ticks.py "$elf" target/ticks.hits --markdown
  echo
  echo "Counted under QEMU by the plugin on the markers around each tick (the probe's touch, the mesh"
  echo "step, three DWT reads). The step takes one of two counts: the smaller with the tool clear of the"
  echo "lobe, the larger with the probe's 16 nodes coupled (the point forces it hands the step); the touch"
  echo "moves with the coupled set too. Cycles are the model's (the loops at their modelled cost, the rest"
  echo "at 2 a cycle: \`python3 ticks.py ELF HITS --markdown\`). The firmware's DWT figures read 0 under"
  echo "QEMU, which has no cycle counter; on the chip it prints the measured worst tick and step."
} > reports/stm32f405.md
cat reports/stm32f405.md

python3 - <<'PY'
import pathlib, re
readme = pathlib.Path("../../README.md")
text = readme.read_text()
for name, path in (("stm32f405", "reports/stm32f405.md"), ("cores", "../mps-cores/reports/cores.md")):
    p = pathlib.Path(path)
    if p.exists():
        body = p.read_text()
        text = re.sub(rf"(<!-- {name}-report -->\n).*?(<!-- /{name}-report -->)",
                      lambda m: m.group(1) + body + m.group(2), text, flags=re.S)
readme.write_text(text)
PY
echo "wrote reports/stm32f405.md and the README's copies"
