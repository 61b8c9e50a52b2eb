#!/usr/bin/env python3
"""The cores' counts as markdown: the fit `a springs + b nodes + c` of every explicit step on
every core, the haptic scenario's step and tick, and the stiff scenario's implicit step. Fails
where a step's count after 13 steps is not its count after 3: fixed work, checked.

    python3 table.py "CORE MACHINE TARGET CPU BOARD" ...   (reads target/counts/CPU.txt)

The stiff step's cycles on the M4F, by the model of `../mps2-an386/cycles.py` (its header
states it): each Thumb-2 loop's instructions at the TRM's timings, times its items a step, the
rest of the step at 2 cycles an instruction, and its baked tables' flash waits."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "mps2-an386"))
import cycles  # noqa: E402
import fit  # noqa: E402

ELF = "target/cortex-m4/thumbv7em-none-eabihf/release/springmesh-mps-cores"
# The implicit step's loops: symbol, and what they run over.
STIFF_LOOPS = {
    "spring": ("springmesh::spring_loop::arm::spring_loop", "springs"),
    "volume": ("springmesh::volume_loop::arm::damped_loop", "tetrahedra"),
    "edge": ("springmesh::block_loop::arm::edge_loop", "springs"),
    "node": ("springmesh::block_loop::arm::node_loop", "nodes"),
    "dot": ("springmesh::cg_loop::arm::dot", "nodes"),
    "update": ("springmesh::cg_loop::arm::update", "nodes"),
    "direction": ("springmesh::cg_loop::arm::direction", "nodes"),
}
NEWTON, CG = 2, 8


def straight(code):
    """Cycles of `code` run once through, by the model (a load right after another takes 1)."""
    c, after_load = 0, False
    for _, mn, ops in code:
        single = mn.startswith(("ldr", "str"))
        c += 1 if single and after_load else cycles.cycles(mn, ops)
        after_load = single
    return c


def stiff_cycles(total, n, s, t):
    """The stiff step's cycles (model) from its instruction count `total` and its mesh."""
    funcs = cycles.disassemble(ELF)
    # Residuals (one before each Newton iteration: fixed work evaluates none after the
    # last), and CG products.
    passes = {"spring": NEWTON, "volume": NEWTON}
    passes.update({k: NEWTON * CG for k in ("edge", "node", "dot", "update", "direction")})
    items = {"springs": s, "nodes": n, "tetrahedra": t}
    insns, parts = 0, {}
    for key, (symbol, over) in STIFF_LOOPS.items():
        body = cycles.loop_body(funcs[symbol])
        count = passes[key] * items[over]
        insns += count * len(body)
        parts[key] = count * (3 + straight(body[:-1]))
    # A tetrahedron's gradients and blocks, once a step: its unflipped path (a flipped edge
    # skips the 9 adds of the other and the branch over them).
    tet = funcs["springmesh::block_loop::arm::tetrahedron"]
    insns += t * (len(tet) - 6 * 9)
    parts["tetrahedron"] = t * (straight(tet) - 6 * 9 + 6 * 2)
    # A spring's blocks, once a step: the ordinary springs' path, which takes the branch
    # (3 cycles, not 1) over the repulsive springs' gate.
    body = cycles.loop_body(funcs["springmesh::block_loop::arm::spring_blocks"])
    (gate,) = [(a, o) for a, mn, o in body if mn.split(".")[0] == "beq"]
    over = int(gate[1].split()[0], 16)
    path = [c for c in body if not gate[0] < c[0] < over]
    insns += s * len(path)
    parts["springs"] = s * (3 + straight(path[:-1]) + 2)
    # Flash: the spring table (16 B, one line, a spring) read by every spring pass, the
    # tetrahedra and their terms (12 + 8 B) by every volume pass and the assembly, a 16-byte
    # line 5 cycles.
    lines_s, lines_t = s, -(-20 * t // 16)
    parts["flash"] = cycles.WAIT_STATES * (
        (NEWTON + NEWTON * CG + 1) * lines_s + (NEWTON + 1) * lines_t)
    parts["rest"] = 2 * (total - insns)
    return parts, insns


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
    stiff = {}
    for cpu, ls in lines.items():
        for line in ls:
            f = line.split()
            if f[1] == "stiff":
                stiff[cpu] = (f[4], f[6], f[8], f[9], int(f[12]))
    if stiff:
        n, s, t, method, _ = next(iter(stiff.values()))
        print(f"| stiff step ({n} nodes, {s} springs, {t} tetrahedra with volume terms, 30 kPa), "
              f"{method} at 10 ms, 2 Newton x 8 CG, 2 kN/m coupling in the solve | "
              + " | ".join(f"{stiff[c[3]][4]:,}" for c in cores) + " |")
    drift = max(abs(int(l.split()[8]) - int(l.split()[10]))
                for ls in lines.values() for l in ls if l.split()[1] == "mesh")
    stiff_drift = max((abs(int(l.split()[10]) - int(l.split()[12]))
                       for ls in lines.values() for l in ls if l.split()[1] == "stiff"), default=0)
    print()
    print(f"Each mesh step is counted after 3 and after 13 steps; the two counts differ by at most "
          f"{drift} instructions on any core, the stiff step's by {stiff_drift}.")
    if drift or stiff_drift:
        sys.exit("a step's count changed between two points of its run: its work is not fixed")
    if "cortex-m4" in stiff and "cortex-m7" in stiff:
        m4, m7 = stiff["cortex-m4"][4], stiff["cortex-m7"][4]
        print()
        print(f"The stiff step at one instruction a cycle: {m4 / 168e3:.1f} ms on a 168 MHz "
              f"Cortex-M4F, a mesh rate of {168e6 / m4:.0f} Hz at most (it issues one a cycle at "
              f"best); {m7 / 480e3:.1f} ms on a 480 MHz Cortex-M7, {480e6 / m7:.0f} Hz (it can "
              f"issue two).")
        n, s, t = (int(x) for x in next(iter(stiff.values()))[:3])
        if os.path.exists(ELF):
            parts, loops = stiff_cycles(m4, n, s, t)
            c = sum(parts.values())
            print()
            print(f"By the cycle model (its Thumb-2 loops, {loops:,} of the M4F's instructions, at "
                  f"the TRM's timings, the rest at 2 cycles an instruction, the tables' flash "
                  f"waits): {c:,.0f} cycles, {c / 168e3:.1f} ms at 168 MHz, a mesh rate of "
                  f"{168e6 / c:.0f} Hz.")
            names = {"spring": f"springs' forces ({NEWTON} residuals)",
                     "volume": f"volume terms' forces ({NEWTON} residuals)",
                     "edge": "CG products, edges", "node": "CG products, nodes",
                     "dot": "CG dot products", "update": "CG updates",
                     "direction": "CG directions", "tetrahedron": "tetrahedra into the matrix",
                     "springs": "springs into the matrix",
                     "flash": "flash waits", "rest": "the rest (Rust, 2 cycles an instruction)"}
            print()
            print("| the stiff step's part (M4F, cycle model) | cycles | share |")
            print("|---|---:|---:|")
            for key, cyc in sorted(parts.items(), key=lambda kv: -kv[1]):
                print(f"| {names[key]} | {cyc:,.0f} | {100 * cyc / c:.0f}% |")


if __name__ == "__main__":
    main()
