#!/usr/bin/env python3
"""The volume terms' cost on the Cortex-M4F, from the firmware's `instructions volume ...`,
`instructions volume-undamped ...`, `instructions mesh ...` and `instructions probe tick ...`
lines (read from a file), and the loops' cycles read from the ELF:

    python3 volume.py ELF target/instructions.txt

For each explicit integrator, the instructions a tetrahedron (the two boxes counted with and
without volume terms: the same nodes and springs), with the terms' dampers and without them
(damping by ratio, the loop without the rate); then the largest near-cubic 6-split liver box
(a x b x c cells, a >= b >= c >= a - 2) whose tick fits 1 ms at 168 MHz by the cycle model of
cycles.py: each spring, node and tetrahedron at its loop's modelled cycles, the rest of the step
(the fit's constant) and the probe's contact tick at 2 cycles an instruction, the probe's
instructions taken a node from its count on the 200-node sheet (its scan is a loop over the
nodes). The box is built at run time, so its tables are in RAM: no flash wait states."""
import sys

import cycles
from fit import fits

BUDGET = 168_000


def box(a, b, c):
    """Nodes, springs and tetrahedra of a 6-split box of a x b x c cells: edges along the axes,
    one diagonal a face, one a cell."""
    nodes = (a + 1) * (b + 1) * (c + 1)
    axes = a * (b + 1) * (c + 1) + (a + 1) * b * (c + 1) + (a + 1) * (b + 1) * c
    faces = a * b * (c + 1) + a * (b + 1) * c + (a + 1) * b * c
    return nodes, axes + faces + a * b * c, 6 * a * b * c


def largest(cost):
    """The near-cubic box with the most nodes whose `cost(nodes, springs, tetrahedra)` fits."""
    best = None
    for a in range(1, 40):
        for b in range(max(1, a - 2), a + 1):
            for c in range(max(1, a - 2), b + 1):
                n, s, t = box(a, b, c)
                if cost(n, s, t) <= BUDGET and (best is None or n > best[0]):
                    best = (n, f"{a}x{b}x{c}")
    return f"{best[0]} ({best[1]})" if best else "none"


def main():
    elf, path = sys.argv[1], sys.argv[2]
    lines = open(path).read().splitlines()
    plain, volume, probe = {}, {}, 0.0
    for line in lines:
        f = line.split()
        if len(f) >= 10 and f[:2] == ["instructions", "mesh"]:
            plain[(f[2], f[7])] = int(f[8])
        if len(f) >= 12 and f[0] == "instructions" and f[1] in ("volume", "volume-undamped"):
            volume[(f[1], f[2], f[9])] = (int(f[8]), int(f[10]))
        if len(f) >= 10 and f[:3] == ["instructions", "probe", "tick"]:
            probe = max(int(f[7]), int(f[9])) / int(f[3])
    fit = fits(lines)
    costs = cycles.loop_costs(elf)
    print("| step | box-4x4x4-five: a tetrahedron | box-7x5x5-six: a tetrahedron | without dampers (box-7x5x5-six) "
          "| largest 6-split box at 1 kHz, probe included (nodes, cells; cycle model) | without dampers "
          "| without volume terms |")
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
        springs, nodes = cycles.STEPS[name]
        cs = costs[springs][1]
        cn = sum(costs[k][1] for k in nodes) + 2 * probe
        c0 = 2 * fit[name][2]

        def cost(per_tet):
            return lambda n, s, t: s * cs + n * cn + t * per_tet + c0

        print(f"| {name} | {damped[0]:.1f} | {damped[1]:.1f} | {undamped:.1f} "
              f"| {largest(cost(costs['volume_damped'][1]))} | {largest(cost(costs['volume_undamped'][1]))} "
              f"| {largest(cost(0))} |")
    print()
    print(f"The probe's contact tick is taken at {probe:.1f} instructions a node (its count on the 200-node"
          " sheet over its nodes), 2 cycles each.")


if __name__ == "__main__":
    main()
