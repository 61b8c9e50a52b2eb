#!/usr/bin/env python3
"""Fails when a public struct or enum of the core has no `defmt::Format`: a derive under the
`defmt` feature, a `summary!` (src/summary.rs), or an impl of its own. Items that exist only
for doc tests (`#[cfg(doctest)]`) are not types of the crate. rustc's
`missing_debug_implementations` does the same for `Debug`; nothing does it for defmt."""
import pathlib
import re
import sys

src = pathlib.Path(__file__).resolve().parent.parent / "src"
files = {p: p.read_text() for p in sorted(src.rglob("*.rs"))}
everything = "\n".join(files.values())
missing = []
for path, text in files.items():
    lines = text.split("\n")
    for i, line in enumerate(lines):
        m = re.match(r"\s*pub (?:struct|enum) (\w+)", line)
        if not m:
            continue
        name = m.group(1)
        j, attrs = i - 1, []
        while j >= 0 and re.match(r"\s*(#\[|///)", lines[j]):
            attrs.append(lines[j])
            j -= 1
        if any("defmt::Format" in a or "cfg(doctest)" in a for a in attrs):
            continue
        if re.search(rf'summary!\("{name}"', everything):
            continue
        if re.search(rf"impl(<[^{{]*>)? defmt::Format for {name}\b", everything):
            continue
        missing.append(f"{path.relative_to(src.parent)}:{i + 1}: {name}")
if missing:
    print("public types without defmt::Format:", *missing, sep="\n  ", file=sys.stderr)
    sys.exit(1)
print(f"every public struct and enum of the core has defmt::Format ({len(files)} files)")
