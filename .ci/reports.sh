#!/usr/bin/env bash
# Reruns every report script (instruction counts by QEMU's plugin, flash and RAM, stack) and
# fails when what they write differs from what is committed: a figure in docs/ or a report
# that no longer matches its command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash examples/mps2-an386/report.sh > /dev/null
bash examples/mps-cores/count.sh > /dev/null
bash examples/stm32f405/report.sh > /dev/null
bash examples/microbit/count.sh > /dev/null
if ! git diff --exit-code --stat -- docs examples/*/reports; then
  git diff -- docs examples/*/reports | head -80
  echo "the reports above differ from what their scripts write now: rerun them and commit" >&2
  exit 1
fi
echo "every report in docs/ and examples/*/reports is what its script writes"
