#!/usr/bin/env python3
"""The cores' counts as markdown: the fit `a springs + b nodes + c` of every explicit step on
every core, and the haptic scenario's step and tick.

    python3 table.py "CORE MACHINE TARGET CPU BOARD" ...   (reads target/counts/CPU.txt)"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "mps2-an386"))
import fit  # noqa: E402


def main():
    cores = [c.split() for c in sys.argv[1:]]
    lines = {c[3]: open(f"target/counts/{c[3]}.txt").read().splitlines() for c in cores}
    fits = {cpu: fit.fits(ls) for cpu, ls in lines.items()}
    names = list(next(iter(fits.values())).keys())
    print("| instructions: a spring / a node (largest residual of the fit) | "
          + " | ".join(f"{c[0]} ({c[1]}, {c[3]})" for c in cores) + " |")
    print("|---|" + "---:|" * len(cores))
    for name in names:
        cells = []
        for c in cores:
            a, b, _, worst, _ = fits[c[3]][name]
            cells.append(f"{a:.1f} / {b:.1f} ({worst:.0f})")
        print(f"| {name} | " + " | ".join(cells) + " |")
    haptic = {}
    for cpu, ls in lines.items():
        for line in ls:
            f = line.split()
            if f[1] == "haptic":
                key = (f[2], f[7], f[4], f[6])
                haptic.setdefault(key, {})[cpu] = int(f[8])
    for (what, method, n, s), by in haptic.items():
        print(f"| haptic {what} ({n} nodes, {s} springs), {method} | "
              + " | ".join(f"{by[c[3]]:,}" for c in cores) + " |")
    drift = max(abs(int(l.split()[8]) - int(l.split()[10]))
                for ls in lines.values() for l in ls if l.split()[1] == "mesh")
    print()
    print(f"Each mesh step is counted after 3 and after 13 steps; the two counts differ by at most "
          f"{drift} instructions on any core.")


if __name__ == "__main__":
    main()
