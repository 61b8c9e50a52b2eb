#!/usr/bin/env python3
"""Cortex-M4F cycle estimate of a step, from the loops' own instructions.

    python3 cycles.py ELF INSTRUCTIONS.txt [--markdown]

QEMU counts instructions, never cycles, so cycles are estimated here by a stated model
(ARM Cortex-M4 TRM, r0p1, tables 3-1 and 7-1) applied to each instruction of each loop body,
read from the firmware's disassembly:

  FPU add, subtract, multiply, abs, move, compare     1
  VMLA / VMLS / VFMA (multiply-accumulate)            3
  VDIV.F32, VSQRT.F32                                 14
  VLDM / VSTM of n registers                          1 + n
  VLDR / VSTR, VMOV core <-> FPU                      2, 1
  LDR / LDRH / STR                                    2, 1 right after another (pipelined)
  integer ALU, MUL, MLA, IT, VMRS                     1
  branch: taken 3 (the TRM's 2 to 4), not taken 1

A step is then springs x (spring loop) + nodes x (the integrator's node loops) + the rest,
taken as the fitted constant c (INSTRUCTIONS.txt, fit.py) at 2 cycles an instruction.

Flash wait states, an assumption silicon must confirm: a mesh built at run time is in RAM
(none); a baked mesh's tables are read from flash every step, at 5 wait states (an STM32F4 at
168 MHz), and stream through the ART accelerator's 8-line data cache, so each 16-byte line of
the spring table (16 bytes a spring) and of the inverse masses (4 a node) costs 5 cycles once a
step. Code is taken to run from the ART's instruction cache (the loops are a few hundred bytes)
with no wait state after its first pass. The MPS2 boards' memories have no wait states: the
model is for the chip."""
import re
import subprocess
import sys

import fit

LOOPS = {
    "spring_loop": ("springmesh::spring_loop::arm::spring_loop", 1),
    "refined_loop": ("springmesh::spring_loop::arm::refined_loop", 2),
    "weights": ("springmesh::node_loop::arm::weights_loop", 1),
    "kick_drift": ("springmesh::node_loop::arm::kick_drift_loop", 1),
    "kick_drift_cycles": ("springmesh::node_loop::arm::kick_drift_cycles_loop", 1),
    "drift_kick": ("springmesh::node_loop::arm::drift_kick_loop", 1),
    "drift_weights": ("springmesh::node_loop::arm::drift_weights_loop", 1),
    "scale": ("springmesh::node_loop::arm::scale_loop", 1),
    "stormer": ("springmesh::node_loop::arm::stormer_loop", 1),
    "volume_damped": ("springmesh::volume_loop::arm::damped_loop", 1),
    "volume_undamped": ("springmesh::volume_loop::arm::undamped_loop", 1),
}

# The integrators of the timing run: spring loop and node loops a step.
STEPS = {
    "explicit_euler": ("spring_loop", ["weights", "drift_kick"]),
    "semi_implicit_euler": ("spring_loop", ["weights", "kick_drift"]),
    "position_verlet": ("spring_loop", ["drift_weights", "kick_drift"]),
    "stormer_verlet": ("spring_loop", ["scale", "weights", "stormer"]),
    "semi_implicit_euler_refined": ("refined_loop", ["weights", "kick_drift_cycles"]),
    "position_verlet_refined": ("refined_loop", ["drift_weights", "kick_drift_cycles"]),
}


def cycles(mnemonic, operands):
    m = mnemonic.split(".")[0]
    if m in ("vdiv", "vsqrt"):
        return 14
    if m in ("vmla", "vmls", "vfma", "vfms", "vnmla", "vnmls"):
        return 3
    if m in ("vldmia", "vstmia", "vldmdb", "vstmdb", "vpush", "vpop"):
        regs = re.search(r"\{(.*)\}", operands).group(1)
        n = 0
        for part in regs.split(","):
            part = part.strip()
            if "-" in part:
                a, b = part.split("-")
                n += int(b[1:]) - int(a[1:]) + 1
            else:
                n += 1
        return 1 + n
    if m in ("vldr", "vstr"):
        return 2
    if m.startswith("ldr") or m.startswith("str"):
        return 2
    return 1


def disassemble(elf):
    out = subprocess.run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", "-C", elf],
                         check=True, capture_output=True, text=True).stdout
    funcs, name = {}, None
    for line in out.splitlines():
        head = re.match(r"^[0-9a-f]+ <(.*)>:$", line)
        if head:
            name = head.group(1)
            funcs[name] = []
            continue
        ins = re.match(r"^\s+([0-9a-f]+):\s+(\S+)\s*(.*)$", line)
        if ins and name:
            funcs[name].append((int(ins.group(1), 16), ins.group(2), ins.group(3)))
    return funcs


def loop_body(code):
    """The instructions from the target of the last backward `bne` (every loop here closes
    with one) to that branch."""
    for k in range(len(code) - 1, -1, -1):
        addr, mn, ops = code[k]
        if mn.split(".")[0] == "bne":
            target = re.match(r"([0-9a-f]+)", ops)
            if target and int(target.group(1), 16) < addr:
                start = int(target.group(1), 16)
                return [c for c in code if start <= c[0] <= addr]
    raise ValueError("no loop")


def loop_costs(elf):
    funcs = disassemble(elf)
    costs = {}
    for key, (symbol, per) in LOOPS.items():
        body = loop_body(funcs[symbol])
        # The closing branch is taken on every iteration but the last.
        c, after_load = 3, False
        for _, mn, ops in body[:-1]:
            single = mn.startswith(("ldr", "str"))
            c += 1 if single and after_load else cycles(mn, ops)
            after_load = single
        costs[key] = (len(body) / per, c / per)
    return costs


WAIT_STATES = 5
LINE = 16


def flash_stalls(nodes, springs):
    """Cycles a step of a baked mesh waits on flash, by the assumption in the header."""
    return WAIT_STATES * -(-(16 * springs + 4 * nodes) // LINE)


def main():
    elf, counts = sys.argv[1], sys.argv[2]
    costs = loop_costs(elf)
    fits = fit.fits(open(counts).read().splitlines())
    # (name, nodes, springs, tables in flash)
    meshes = [("box-7x5x5-six", 288, 1527, False), ("lobe (baked, flash waits included)", 840, 4674, True)]
    budget = 168_000
    if "--markdown" in sys.argv:
        print("| loop | instructions an item | cycles an item (model) |")
        print("|---|---:|---:|")
        for key, (i, c) in costs.items():
            item = ("spring" if key in ("spring_loop", "refined_loop")
                    else "tetrahedron" if key.startswith("volume") else "node")
            print(f"| {key} | {i:.1f} a {item} | {c:.1f} |")
        print()
        print("| step | cycles a spring | cycles a node | "
              + " | ".join(f"{m} ({n} nodes, {s} springs): cycles, 1 kHz at 168 MHz" for m, n, s, _ in meshes) + " |")
        print("|---|---:|---:|" + "---:|" * len(meshes))
        for name, (springs, nodes) in STEPS.items():
            cs = costs[springs][1]
            cn = sum(costs[k][1] for k in nodes)
            c0 = 2 * fits[name][2] if name in fits else 0
            cells = []
            for _, n, s, flash in meshes:
                total = s * cs + n * cn + c0 + (flash_stalls(n, s) if flash else 0)
                cells.append(f"{total:,.0f}, {'fits' if total <= budget else 'over'}")
            print(f"| {name} | {cs:.1f} | {cn:.1f} | " + " | ".join(cells) + " |")
    else:
        for key, (i, c) in costs.items():
            print(f"{key}: {i:.1f} instructions, {c:.1f} cycles an item")


if __name__ == "__main__":
    main()
