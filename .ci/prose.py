#!/usr/bin/env python3
"""Fails on a figure in the prose of README.md, docs/*.md or an example's README.md that no
checked block shows: every measured number a page states must also stand in a block that CI
reruns, one quoted under an `<!-- output: COMMAND -->` marker (`.ci/figures.py` reruns the
command) or a report between `<!-- NAME-report -->` markers (`.ci/reports.sh` rewrites it).

A figure is a number of three or more significant digits (18,215; 0.996; 121.6): what a run
measures reads that way, where a setting a page chooses reads round (1 kHz, a 4 mm tool,
nu 0.45). Prose is every line outside fenced blocks and tables; the blocks' numbers are their
own scripts' to check. A stated constant that is not measured (a chip's clock, a year, a
version) is listed with its reason in `.ci/prose-constants.txt`, one `NUMBER  reason` a line;
a year (1950 to 2039, as citations give it) passes as it is.

    python3 .ci/prose.py        (from anywhere)
"""
import pathlib
import re
import sys

root = pathlib.Path(__file__).resolve().parent.parent
files = [
    root / "README.md",
    *sorted((root / "docs").glob("*.md")),
    *sorted(root.glob("examples/*/README.md")),
    root / "web" / "README.md",
]
number = re.compile(r"(?<![\w.\-/#^])(\d[\d,]*(?:\.\d+)?)(?![\w]|\.\d)")
constants = {
    line.split()[0]
    for line in (root / ".ci" / "prose-constants.txt").read_text().splitlines()
    if line.strip() and not line.startswith("#")
}


def significant(figure):
    digits = figure.replace(",", "")
    if "." in digits:
        return len(digits.replace(".", "").lstrip("0"))
    return len(digits.lstrip("0").rstrip("0"))


prose = []  # (page, line number, text)
for path in files:
    inside, report = False, None
    for i, line in enumerate(path.read_text().split("\n"), 1):
        opening = re.match(r"^<!-- ([a-z0-9-]+-report) -->$", line)
        if opening:
            report = opening.group(1)
            continue
        if report and line == f"<!-- /{report} -->":
            report = None
            continue
        if line.startswith("```"):
            inside = not inside
            continue
        if not (inside or report or line.startswith("|") or line.startswith("<!--")):
            prose.append((path, i, line))
# Output blocks count only under their marker: figures.py checks those.
marked = []
for path in files:
    lines = path.read_text().split("\n")
    for i, line in enumerate(lines):
        if line.startswith("<!-- output: "):
            end = next(j for j in range(i + 2, len(lines)) if lines[j].startswith("```"))
            marked.extend(lines[i + 2 : end])
        opening = re.match(r"^<!-- ([a-z0-9-]+-report) -->$", line)
        if opening:
            end = lines.index(f"<!-- /{opening.group(1)} -->", i)
            marked.extend(lines[i + 1 : end])
shown = "\n".join(marked)

unchecked = 0
for path, i, line in prose:
    for m in number.finditer(line):
        figure = m.group(1).rstrip(",")
        if significant(figure) < 3 or figure in constants:
            continue
        if re.fullmatch(r"19[5-9]\d|20[0-3]\d", figure):
            continue  # a year, as citations give it
        if re.search(rf"(?<![\d.,]){re.escape(figure)}(?![\d]|\.\d)", shown):
            continue
        unchecked += 1
        print(f"{path.relative_to(root)}:{i}: {figure} is in no checked block: {line.strip()[:90]}", file=sys.stderr)
if unchecked:
    sys.exit(f"{unchecked} figures in prose that no checked block shows")
print(f"every figure in the prose of {len(files)} pages stands in a checked block")
