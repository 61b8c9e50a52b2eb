#!/usr/bin/env bash
# Writes reports/size.md, reports/stack.md and reports/instructions.md from the firmware builds
# and a QEMU run, and puts them into docs/ between their markers.
#   bash firmware/mps2-an386/report.sh
set -euo pipefail
cd "$(dirname "$0")"
# Scratch files stay here; the builds go to CARGO_TARGET_DIR when it is set.
mkdir -p target
mkdir -p reports

# .text .rodata .data .bss of an ELF, in bytes.
sections() {
  arm-none-eabi-size -A "$1" |
    awk '$1==".text"{t=$2} $1==".rodata"{r=$2} $1==".data"{d=$2} $1==".bss"{b=$2} END{print t, r, d, b}'
}

{
  echo "| mesh | nodes | springs | integrators | flash (.text + .rodata + .data) | RAM (.data + .bss) |"
  echo "|---|---:|---:|---|---:|---:|"
  for mesh in 50 200 800; do
    case $mesh in 50) dims="10 x 5"; n=50; s=157 ;; 200) dims="20 x 10"; n=200; s=712 ;; 800) dims="40 x 20"; n=800; s=3022 ;; esac
    for set in only-verlet all; do
      feats="mesh-$mesh"; [ "$set" = only-verlet ] && feats="$feats,only-verlet"
      [ "$mesh" = 200 ] && feats=${feats/mesh-200/}
      feats=${feats#,}
      cargo build -q --release --bin size ${feats:+--features $feats}
      read -r text rodata data bss < <(sections ${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/size)
      label=$([ "$set" = only-verlet ] && echo "position Verlet" || echo "all nine")
      echo "| $dims | $n | $s | $label | $((text + rodata + data)) B | $((data + bss)) B |"
    done
  done
  for set in only-verlet all; do
    feats="lobe"; [ "$set" = only-verlet ] && feats="$feats,only-verlet"
    cargo build -q --release --bin size --features $feats
    read -r text rodata data bss < <(sections ${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/size)
    label=$([ "$set" = only-verlet ] && echo "position Verlet" || echo "all nine")
    echo "| baked lobe (flash tables) | 840 | 4674 | $label | $((text + rodata + data)) B | $((data + bss)) B |"
    [ "$set" = only-verlet ] && lobe_ram=$((data + bss))
  done
  echo
  echo "A mesh built at run time lives in a \`MeshBuffer\`: \`20 N + 16 S + 20 T\` bytes (rest position, mass and"
  echo "inverse mass a node; 16 bytes a spring). The state is \`36 N\` (\`State::<N>::BYTES\`), the loads \`16 L\` for"
  echo "\`L\` point forces. A baked mesh stays in flash: the lobe with position Verlet takes $lobe_ram bytes of RAM for"
  echo "its 840 nodes and 4674 springs, $(awk "BEGIN{printf \"%.1f\", $lobe_ram / 840}") bytes a node and none a spring (state, 4 point loads and cortex-m-rt's own words)."
  echo "With every integrator the RAM adds their scratch: Stormer Verlet 12 N, implicit Euler 68 N, PBD 12 N, XPBD 12 N + 4 S,"
  echo "each refined step 4 S (its kept inverse lengths)."
  echo
  echo "Flash of one step with everything it calls, in this profile (opt-level \"s\", fat LTO): the size"
  echo "build with that integrator alone (\`--features lobe,only-NAME\`) less the build with none (\`only-none\`):"
  echo
  echo "| step | flash with its callees | within 2 KiB |"
  echo "|---|---:|---|"
  cargo build -q --release --bin size --features lobe,only-none
  read -r t0 r0 d0 _ < <(sections ${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/size)
  base=$((t0 + r0 + d0))
  for pair in explicit:explicit_euler semi:semi_implicit_euler stormer:stormer_verlet verlet:position_verlet \
              semi-refined:semi_implicit_euler_refined verlet-refined:position_verlet_refined; do
    f=${pair%%:*}; name=${pair#*:}
    cargo build -q --release --bin size --features lobe,only-$f
    read -r t r d _ < <(sections ${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/size)
    bytes=$((t + r + d - base))
    echo "| $name | $bytes B | $([ $bytes -le 2048 ] && echo yes || echo no) |"
  done
  echo
  cargo build -q --release --bin springmesh-mps2-an386
  echo "Largest stack frames of the firmware (release, fat LTO, every integrator and the whole API"
  echo "tour), read from its disassembly by \`python3 frames.py\` (\`check.sh\` fails above 1024 bytes):"
  echo
  echo "| frame (bytes) | function |"
  echo "|---:|---|"
  python3 frames.py ${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/springmesh-mps2-an386 --top 8 |
    awk '{f=$1; $1=""; sub(/^ /, ""); printf "| %s | `%s` |\n", f, $0}'
} > reports/size.md

out=$(timeout 900 cargo run -q --release --bin springmesh-mps2-an386)
{
  echo "Peak stack (bytes) under QEMU, measured by painting the stack before each call and finding"
  echo "the deepest word overwritten after it (interrupts masked):"
  echo
  echo "| operation | peak stack |"
  echo "|---|---:|"
  echo "$out" | awk '/^stack / {n=$(NF-1); $1=""; $NF=""; $(NF-1)=""; sub(/^ +/, ""); sub(/ +$/, ""); printf "| %s | %s B |\n", $0, n}'
  echo
} > reports/stack.md
echo "$out" | grep '^instructions ' > target/instructions.txt
elf=${CARGO_TARGET_DIR:-target}/thumbv7em-none-eabihf/release/springmesh-mps2-an386
{
  echo "Instructions of one step on six meshes of 1.0 to 5.3 springs a node, counted exactly under QEMU"
  echo "(\`-icount shift=6\`: SysTick ticks x 40 / 64), fitted as \`instructions = a springs + b nodes + c\`"
  echo "by least squares (\`python3 fit.py target/instructions.txt --markdown\`, this profile):"
  echo
  echo "| mesh | nodes | springs | springs a node |"
  echo "|---|---:|---:|---:|"
  echo "$out" | awk '/^instructions mesh .* semi_implicit_euler / && !/refined/ {printf "| %s | %s | %s | %.2f |\n", $3, $5, $7, $7 / $5}'
  echo
  python3 fit.py target/instructions.txt --markdown
  echo
  echo "\`c_semi_implicit_euler\` and \`c_position_verlet\` are the plain C steps of \`scenarios/c/step.c\` (the"
  echo "host bench's), compiled by arm-none-eabi-gcc -O3 for the M4F without contracted multiply-adds; the firmware"
  echo "checks that 20 of their steps give the kernel's bits before counting them. PBD's and implicit Euler's work"
  echo "also follows their tetrahedra and iterations, so a fit on springs and nodes alone describes them poorly. \`*_refined\` are the steps with refined lengths"
  echo "(\`integrate::Refined\`: no VSQRT or VDIV, written for cycles rather than instructions)."
  echo "Each step is counted twice, after 3 and after 53 steps:"
  echo "$out" | awk '/^instructions mesh/ {d=$9-$11; if (d<0) d=-d; if (d>m) m=d} END {printf "the two counts differ by at most %d instructions (SysTick resolves about 2), so the work does not depend on the state.\n", m}'
  echo
  echo "Cycles, estimated from the loops' own instructions by the Cortex-M4 TRM's timings"
  echo "(\`python3 cycles.py ELF target/instructions.txt --markdown\`; the model is written out in its header:"
  echo "FPU ops 1 cycle, VMLA 3, VDIV and VSQRT 14, VLDM/VSTM 1 + n, loads 2 (1 when pipelined), taken"
  echo "branches 3; the rest of a step at 2 cycles an instruction; a baked mesh's tables read from flash"
  echo "at 5 wait states a 16-byte line, as on an STM32F4 at 168 MHz, the code from the ART's cache). QEMU"
  echo "counts no cycles; only silicon measures them, the flash waits among them:"
  echo
  python3 cycles.py "$elf" target/instructions.txt --markdown
  echo
  echo "$out" | awk '/^instructions lobe/ {printf "The baked organ sample (scenarios/data/lobe_baked.rs, %s nodes, %s springs) takes %s instructions per position Verlet step.\n\n", $3, $5, $8}'
  echo "$out" | awk '/^instructions build/ {printf "Building the %s-node, %s-spring liver box at run time (its %s tetrahedra kept) takes %s instructions.\n\n", $5, $7, $9, $10}'
  echo "$out" | awk '/^instructions probe tick/ {printf "The haptic probe'"'"'s contact tick (scan of all %s nodes, coupling, limits) takes %s instructions on one tick and %s on another, on top of the mesh step.\n", $4, $8, $10}'
  echo
  echo "Volume terms (\`Material::with_volume_term\`): the two boxes counted again with them, the same"
  echo "nodes and springs, so the difference is the tetrahedra's; with the liver's dampers (\`c_v = tau k_v\`)"
  echo "and without (damping by ratio: the volume loop then skips the rate and the velocities); the largest"
  echo "box by the cycle model, probe included (\`python3 volume.py ELF target/instructions.txt\`). A volume term is 8 bytes beside its 12-byte"
  echo "tetrahedron: in RAM in a \`MeshBuffer\` (which keeps room for them), in flash in a baked mesh that has them."
  echo "PBD's figure is its ten sweeps of the volume constraints (there they are constraints, as in XPBD):"
  echo
  python3 volume.py "$elf" target/instructions.txt
} > reports/instructions.md

python3 - <<'PY'
import re, pathlib
readme = pathlib.Path("../../docs/performance.md")
text = readme.read_text()
for name in ("size", "stack", "instructions"):
    body = pathlib.Path(f"reports/{name}.md").read_text()
    text = re.sub(rf"(<!-- {name}-report -->\n).*?(<!-- /{name}-report -->)", lambda m: m.group(1) + body + m.group(2), text, flags=re.S)
readme.write_text(text)
PY
echo "wrote reports/size.md, stack.md and instructions.md, and the copies in docs/"
