#!/usr/bin/env bash
# Reruns every report script (instruction counts by QEMU's plugin, flash and RAM, stack), writes
# what they print into docs/ and firmware/*/reports, and fails when that differs from what is
# committed: a figure that no longer matches its command. Run it to regenerate them too.
#
# The scripts run in a copy of the tracked files at one fixed path: cargo derives a path
# dependency's crate hash from its absolute path, and the hash moves a firmware's code by a
# few bytes (8 B of the STM32F405's .text between two checkouts), so that every checkout, CI's
# among them, writes the same figures.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$PWD
fixed=${TMPDIR:-/tmp}/springmesh-reports
rm -rf "$fixed/src"
mkdir -p "$fixed/src"
git ls-files -z | tar --null -T - -cf - | tar -xf - -C "$fixed/src"
export CARGO_TARGET_DIR=$fixed/target
PLUGIN=$(bash host-tests/tools/qemu-insn-count/build.sh "$fixed/plugin" | tail -1)
export PLUGIN
(
  cd "$fixed/src"
  bash firmware/mps2-an386/report.sh > /dev/null
  bash firmware/mps-cores/count.sh > /dev/null
  bash firmware/stm32f405/report.sh > /dev/null
  bash firmware/microbit/count.sh > /dev/null
)
for f in docs/*.md firmware/*/reports/*.md; do
  cp "$fixed/src/$f" "$repo/$f"
done
if ! git diff --exit-code --stat -- docs firmware/*/reports; then
  git diff -- docs firmware/*/reports | head -80
  echo "the reports above differ from what their scripts write now: commit them" >&2
  exit 1
fi
echo "every report in docs/ and firmware/*/reports is what its script writes"
