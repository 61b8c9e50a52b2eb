#!/usr/bin/env bash
# Counts the explicit steps and the haptic scenario on the Cortex-M4F, M7, M33 and M55 under
# QEMU, instruction by instruction (the plugin in host-tests/tools/qemu-insn-count, built on
# first use), fits `a springs + b nodes + c` per step and core, and writes reports/cores.md.
#   bash firmware/mps-cores/count.sh           (PLUGIN=path/libmarker.so to use a built one)
#   bash firmware/mps-cores/count.sh --check   (CI: builds and runs on every core, no counts)
set -euo pipefail
cd "$(dirname "$0")"
check=$([ "${1:-}" = --check ] && echo 1 || echo "")
if [ -z "$check" ]; then
  plugin=${PLUGIN:-$(bash ../../host-tests/tools/qemu-insn-count/build.sh "$PWD/target/plugin" | tail -1)}
fi
mkdir -p reports target/counts
# core, QEMU machine, Rust target, LLVM CPU, feature (memory map)
cores=(
  "Cortex-M4F mps2-an386 thumbv7em-none-eabihf cortex-m4 an386"
  "Cortex-M7 mps2-an500 thumbv7em-none-eabihf cortex-m7 an386"
  "Cortex-M33 mps2-an505 thumbv8m.main-none-eabihf cortex-m33 an505"
  "Cortex-M55 mps3-an547 thumbv8m.main-none-eabihf cortex-m55 an547"
)
for c in "${cores[@]}"; do
  read -r core machine target cpu board <<< "$c"
  feats=(); [ "$board" = an386 ] || feats=(--features "$board")
  RUSTFLAGS="-C link-arg=-Tlink.x -C target-cpu=$cpu" \
    cargo build -q --release --target "$target" "${feats[@]}" --target-dir "target/$cpu"
  elf=target/$cpu/$target/release/springmesh-mps-cores
  begin=$(arm-none-eabi-nm "$elf" | awk '$3=="count_begin"{print $1}')
  end=$(arm-none-eabi-nm "$elf" | awk '$3=="count_end"{print $1}')
  counter=(); [ -n "$check" ] || counter=(-plugin "$plugin,mark=0x$begin,mark=0x$end,out=target/counts/$cpu.hits")
  timeout 600 qemu-system-arm -machine "$machine" -cpu "$cpu" -nographic \
    -semihosting-config enable=on,target=native "${counter[@]}" \
    -kernel "$elf" | tr -d '\r' > "target/counts/$cpu.out"
  grep -q '^done, 0 failures$' "target/counts/$cpu.out"
  if [ -n "$check" ]; then
    echo "$core ($machine, $cpu): every step and tick ran, flash $(arm-none-eabi-size "$elf" | awk 'NR==2{print $1 + $2}') B"
    continue
  fi
  python3 pair.py "target/counts/$cpu.out" "target/counts/$cpu.hits" > "target/counts/$cpu.txt"
  echo "$core ($machine, $cpu): $(grep -c . "target/counts/$cpu.txt") counts"
done
[ -n "$check" ] && exit 0
python3 table.py "${cores[@]}" > reports/cores.md
cat reports/cores.md
