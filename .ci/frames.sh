#!/usr/bin/env bash
# No function in any firmware ELF keeps a stack frame over 1 KiB, so that the stack a chip
# needs is its loop's, not its set-up's: the prologue of every function of every release ELF
# the firmware checks and the reports built (examples/*/target and firmware/*/target, and the reports' fixed copy),
# read by firmware/mps2-an386/frames.py. Fails when none is found.
set -euo pipefail
cd "$(dirname "$0")/.."
fixed=${TMPDIR:-/tmp}/springmesh-reports
status=0
n=0
# mps-cores builds each core into a directory of its own (target/CPU/TARGET).
for elf in examples/*/target/thumbv*/release/* firmware/*/target/thumbv*/release/* firmware/*/target/*/thumbv*/release/* \
  "$fixed"/target/thumbv*/release/* "$fixed"/src/firmware/*/target/*/thumbv*/release/*; do
  [ -f "$elf" ] || continue
  python3 -c "import sys; sys.exit(open(sys.argv[1], 'rb').read(4) != b'\x7fELF')" "$elf" || continue
  n=$((n + 1))
  echo "$elf: $(python3 firmware/mps2-an386/frames.py "$elf" --top 1)"
  python3 firmware/mps2-an386/frames.py "$elf" --top 1 --limit 1024 > /dev/null || status=1
done
[ "$n" -gt 0 ] || { echo "no firmware ELF found" >&2; exit 1; }
[ "$status" = 0 ] || { echo "a firmware function keeps a frame over 1024 B" >&2; exit 1; }
echo "$n firmware ELFs, no frame over 1024 B"
