#!/usr/bin/env python3
"""Reruns every command whose output README.md or docs/*.md quotes under a marker

    <!-- output: COMMAND -->
    ```text
    a line the command prints
    a line with ... where the command's own line has more (a timing, a list)
    ```

and fails when a quoted line is no longer printed. A quoted line matches an output line when
it is part of it (a test harness may print its progress before it), or, with `...` in it,
when its pieces appear in that line in order.

    python3 .ci/figures.py [FILE ...]      (from anywhere; default: README.md, docs/*.md, and
                                            the README.md of the examples and of web/)
"""
import pathlib
import re
import subprocess
import sys

root = pathlib.Path(__file__).resolve().parent.parent
files = [pathlib.Path(f) for f in sys.argv[1:]] or [
    root / "README.md",
    *sorted((root / "docs").glob("*.md")),
    *sorted(root.glob("examples/*/README.md")),
    root / "web" / "README.md",
]
marker = re.compile(r"^<!-- output: (.+) -->$")


def matches(quoted, printed):
    at = 0
    for piece in (p.strip() for p in quoted.split("...")):
        found = printed.find(piece, at)
        if found < 0:
            return False
        at = found + len(piece)
    return True


failures, checked = 0, 0
for path in files:
    lines = path.read_text().split("\n")
    for i, line in enumerate(lines):
        m = marker.match(line)
        if not m:
            continue
        command = m.group(1)
        assert lines[i + 1].startswith("```"), f"{path}:{i + 2}: no block after the marker"
        end = next(j for j in range(i + 2, len(lines)) if lines[j].startswith("```"))
        quoted = [q.rstrip() for q in lines[i + 2 : end] if q.strip()]
        run = subprocess.run(command, shell=True, cwd=root, capture_output=True, text=True)
        printed = [p.rstrip() for p in (run.stdout + run.stderr).split("\n")]
        if run.returncode != 0:
            print(f"{path.name}:{i + 1}: `{command}` exited {run.returncode}", file=sys.stderr)
            failures += 1
            continue
        for k, q in enumerate(quoted):
            checked += 1
            if not any(matches(q, p) for p in printed):
                print(f"{path.name}:{i + 3 + k}: `{command}` no longer prints: {q}", file=sys.stderr)
                failures += 1
if failures:
    sys.exit(f"{failures} quoted figures differ from what their commands print")
print(f"{checked} quoted lines, each printed by its command")
