#!/usr/bin/env bash
# Writes reports/stm32f405.md (flash over every loadable section and RAM against the chip's,
# peak stack from the reset stack pointer, instructions against QEMU's budget and modelled
# cycles of every haptic tick) from the firmware's builds and a QEMU run with the
# instruction-counting plugin, and puts it, with firmware/mps-cores' reports/cores.md if
# present, into docs/ between their markers.
#   bash firmware/stm32f405/report.sh        (PLUGIN=path/libmarker.so to use a built one)
set -euo pipefail
cd "$(dirname "$0")"
# Scratch files stay here; the builds go to CARGO_TARGET_DIR when it is set.
mkdir -p target
plugin=${PLUGIN:-$(bash ../../host-tests/tools/qemu-insn-count/build.sh "$PWD/target/plugin" | tail -1)}
elf=${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/springmesh-stm32f405
source sizes.sh
mkdir -p reports

cargo build -q --release --features defmt
read -r defmt_flash _ < <(sizes "$elf")
cargo build -q --release --config .cargo/qemu.toml
read -r flash statics < <(sizes "$elf")
read -r vectors text rodata data < <(arm-none-eabi-size -A "$elf" |
  awk '$1==".vector_table"{v=$2} $1==".text"{t=$2} $1==".rodata"{r=$2} $1==".data"{d=$2} END{print v, t, r, d}')
begin=$(arm-none-eabi-nm "$elf" | awk '$3=="count_begin"{print $1}')
end=$(arm-none-eabi-nm "$elf" | awk '$3=="count_end"{print $1}')
step=$(arm-none-eabi-nm "$elf" | awk '$3=="count_split"{print $1}')
# The device port's observer and controller, one call of Port::output a tick.
read -r port _ < <(arm-none-eabi-nm -C "$elf" | awk '$3=="springmesh::port::Port::output"{print $1}')
# Its callers: the probe's finish, and the two-rate run's device loop.
read -r lo size < <(arm-none-eabi-nm -C -S "$elf" | awk '$4=="springmesh::probe::Probe<_>::finish"{print $1, $2}')
hi=$(printf '%x' $((16#$lo + 16#$size)))
read -r lo2 size2 < <(arm-none-eabi-nm -C -S "$elf" | awk '$4=="springmesh::haptic_loop::HapticLoop::tick"{print $1, $2}')
hi2=$(printf '%x' $((16#$lo2 + 16#$size2)))
out=$(timeout 600 qemu-system-arm -machine netduinoplus2 -nographic \
  -semihosting-config enable=on,target=native -icount shift=4,sleep=off \
  -plugin "$plugin,mark=0x$begin,mark=0x$end,mark=0x$step,start=0x$port,end=0x$lo:0x$hi,end=0x$lo2:0x$hi2,out=target/ticks.hits" \
  -kernel "$elf" | tr -d '\r')
echo "$out" | grep -q '^done, 0 failures$'
stack=$(echo "$out" | sed -n 's/.*peak stack \([0-9]*\) B.*$/\1/p' | sort -n | tail -1)
{
  echo "| part | where | bytes | of the chip's |"
  echo "|---|---|---:|---:|"
  echo "| vector table (\`.vector_table\`) | flash | $vectors | |"
  echo "| code and constants, the coarse lobe's tables among them (\`.text\` + \`.rodata\`) | flash | $((text + rodata)) | |"
  echo "| initial values of statics (\`.data\`) | flash, copied to RAM | $data | |"
  echo "| flash, USART build: every loadable section | flash | $flash | $(awk "BEGIN{printf \"%.1f%%\", 100 * $flash / 1048576}") of 1 MiB |"
  echo "| flash, defmt build: every loadable section | flash | $defmt_flash | $(awk "BEGIN{printf \"%.1f%%\", 100 * $defmt_flash / 1048576}") of 1 MiB |"
  echo "| statics: golden scenarios, haptic state, probe, kept lengths, the stiff scenario (\`.data\` + \`.bss\` + \`.uninit\`) | RAM | $statics | |"
  echo "| peak stack, from the reset stack pointer: main's frame, the golden scenarios or the haptic loop with SysTick and PendSV stacked (painted) | RAM | $stack | |"
  echo "| RAM used, USART build | RAM | $((statics + stack)) | $(awk "BEGIN{printf \"%.1f%%\", 100 * $((statics + stack)) / 131072}") of 128 KiB |"
  echo
  echo "Of the statics, the haptic loop's own (state, gravity, probe, both integrators and the kept"
  ticker=$(arm-none-eabi-nm -S -C "$elf" | awk '/ springmesh_stm32f405::ticker::TICKER$/ {print $2}')
  stiff=$(arm-none-eabi-nm -S -C "$elf" | awk '/::STIFF$/ {print $2}')
  echo "inverse lengths of the refined one) are $((16#$ticker)) bytes, the stiff scenario's (state, probe,"
  echo "coupling, implicit step and its assembled matrix) $((16#$stiff)); the rest is the golden scenarios' storage."
  echo
  python3 ticks.py "$elf" target/ticks.hits --markdown
  echo
  echo "Counted under QEMU by the plugin on the markers around each tick (the probe's touch, the mesh"
  echo "step, three DWT reads). The step takes one of a few counts: the smaller with the tool clear of the"
  echo "lobe, the larger with the probe's nodes coupled (the point forces it hands the step); the touch"
  echo "moves with the coupled set too. The proxy's touch is worst on the tick of first contact (its scan"
  echo "of the boundary's 196 triangles, the walk, the shading and the reaction's patch); in contact it takes"
  echo "about half that. The proxy with refined lengths runs untimed here (its hash only): its step alone"
  echo "takes most of QEMU's budget (the refined row's), and the proxy's touch would pass it. Two budgets,"
  echo "side by side: QEMU's is an instruction count (at"
  echo "\`-icount shift=4\` an instruction takes 16 ns, so a millisecond holds 62,500 of them, 2.7 cycles an"
  echo "instruction at 168 MHz), and it decides only whether the emulated loop misses a period. The chip's"
  echo "is cycles: by the model (\`python3 ticks.py ELF HITS --markdown\`: the loops at their modelled cost,"
  echo "the rest at 2 a cycle, and 5 flash wait states on each 16-byte line of the baked tables a tick"
  echo "reads, the ART's caches holding the code but not the tables), and that decides on silicon, where"
  echo "the firmware prints DWT's measured worst tick and step (they read 0 under QEMU, which has no cycle"
  echo "counter). Silicon must confirm the model's cycles, the flash waits among them."
} > reports/stm32f405.md
cat reports/stm32f405.md

python3 - <<'PY'
import pathlib, re
readme = pathlib.Path("../../docs/firmware.md")
text = readme.read_text()
for name, path in (("stm32f405", "reports/stm32f405.md"), ("cores", "../mps-cores/reports/cores.md")):
    p = pathlib.Path(path)
    if p.exists():
        body = p.read_text()
        text = re.sub(rf"(<!-- {name}-report -->\n).*?(<!-- /{name}-report -->)",
                      lambda m: m.group(1) + body + m.group(2), text, flags=re.S)
readme.write_text(text)
PY
echo "wrote reports/stm32f405.md and the copies in docs/"
