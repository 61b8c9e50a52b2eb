#!/usr/bin/env python3
"""The volume terms' cost on the Cortex-M4F, from the firmware's `instructions volume ...`,
`instructions volume-undamped ...` and `instructions mesh ...` lines (read from a file):

    python3 volume.py target/instructions.txt

For each explicit integrator, the instructions a tetrahedron (the two boxes counted with and
without volume terms: the same nodes and springs), with the terms' dampers and without them
(damping by ratio, the loop without the rate), and the largest 6-split liver box with volume
terms whose step fits 168,000 instructions (1 kHz at 168 MHz at one instruction a cycle, an
upper bound: the M4's loads, VMLA and VDIV take more)."""
import sys

from fit import fits


def main():
    lines = open(sys.argv[1]).read().splitlines()
    plain, volume = {}, {}
    for line in lines:
        f = line.split()
        if len(f) >= 10 and f[:2] == ["instructions", "mesh"]:
            plain[(f[2], f[7])] = int(f[8])
        if len(f) >= 12 and f[0] == "instructions" and f[1] in ("volume", "volume-undamped"):
            volume[(f[1], f[2], f[9])] = (int(f[8]), int(f[10]))
    fit = fits(lines)
    print("| step | box-4x4x4-five: a tetrahedron | box-7x5x5-six: a tetrahedron | without dampers (box-7x5x5-six) "
          "| largest 6-split box at 1 kHz (nodes) | without dampers | without volume terms |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for name in dict.fromkeys(n for _, _, n in volume):
        per = {}
        for label in ("volume", "volume-undamped"):
            for mesh in ("box-4x4x4-five", "box-7x5x5-six"):
                tets, count = volume[(label, mesh, name)]
                per[(label, mesh)] = (count - plain[(mesh, name)]) / tets
        damped = [per[("volume", m)] for m in ("box-4x4x4-five", "box-7x5x5-six")]
        undamped = per[("volume-undamped", "box-7x5x5-six")]
        if name == "pbd":
            # Its constraint sweeps follow its tetrahedra too: the fit on springs and nodes
            # does not describe it.
            print(f"| {name} | {damped[0]:.1f} | {damped[1]:.1f} | {undamped:.1f} | | | |")
            continue
        a, b, c, _, _ = fit[name]
        # A large 6-split box: about 7 springs and 6 tetrahedra a node.
        largest = lambda per_tet: (168_000 - c) / (7 * a + b + 6 * per_tet)
        print(f"| {name} | {damped[0]:.1f} | {damped[1]:.1f} | {undamped:.1f} | {largest(damped[1]):.0f} "
              f"| {largest(undamped):.0f} | {largest(0):.0f} |")


if __name__ == "__main__":
    main()
