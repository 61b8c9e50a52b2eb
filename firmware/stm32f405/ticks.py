#!/usr/bin/env python3
"""Instructions and estimated Cortex-M4F cycles of every haptic tick, from a QEMU run with the
instruction-counting plugin on the markers `count_begin`, `count_end` and `count_split` (in
that order of mark= arguments; the split starts the step):

    python3 ticks.py ELF HITS [--markdown]

The ticks come in the firmware's order: haptic.rs's TICKS a method, METHODS in order. Cycles
follow the model of firmware/mps2-an386/cycles.py (its header states it): each spring and node
at its loop's modelled cost, the rest of the tick at 2 cycles an instruction, plus the flash
wait states of the tables the tick reads (WAIT_STATES below states the assumption)."""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "mps2-an386"))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "mps-cores"))
import cycles  # noqa: E402
import pair  # noqa: E402

# The timed loops, in the firmware's order (main.rs: the proxy with refined lengths runs
# untimed under QEMU).
LOOPS = [("haptic", "position_verlet"), ("haptic", "position_verlet_refined"),
         ("proxy", "position_verlet")]
TICKS = 1000
NODES, SPRINGS = 139, 746
BUDGET = 168_000
# QEMU at -icount shift=4 runs 2^4 ns an instruction: 62,500 instructions a millisecond. That
# is what "0 periods missed" under QEMU means, not a time on the chip.
QEMU_BUDGET = 1_000_000 // 16

# Flash wait states, an assumption silicon must confirm: at 168 MHz the F405 reads flash with 5
# wait states. The baked tables a tick reads (the spring table, 16 bytes a spring; the inverse
# masses, 4 bytes a node, read by the node loop and again by the probe's contact scan) stream
# through the ART accelerator's data cache, 8 lines of 16 bytes, so every line of them misses
# once a tick and costs the 5 wait states. The code is taken to run from the ART's instruction
# cache (64 lines: the loops are a few hundred bytes) with no wait state after its first pass.
WAIT_STATES = 5
LINE = 16
TABLE_BYTES = SPRINGS * 16 + 2 * NODES * 4
# The proxy also reads the boundary's tables (12 bytes a triangle) in its scan for first
# contact: counted twice over, a bound for the scan's corner reads and the walk's.
PROXY_BYTES = 196 * 12


def flash_stalls():
    """Cycles a tick waits on flash by the assumption above."""
    return WAIT_STATES * -(-TABLE_BYTES // LINE)


def ticks(path):
    """(tick, step) instructions of every tick: begin to end, and split to end."""
    out, start, step = [], None, None
    for marker, n in pair.hits(path):
        if marker == 0:
            start = n
        elif marker == 2:
            step = n
        elif start is not None and step is not None:
            out.append((n - start, n - step))
            start, step = None, None
    return out


def port_calls(path):
    """Instructions of every call of `Port::output` (the plugin's region lines), callees and
    return included."""
    return [int(f[2]) for f in (line.split() for line in open(path)) if f[0] == "region"]


def main():
    elf, hits = sys.argv[1], sys.argv[2]
    costs = cycles.loop_costs(elf)
    counts = ticks(hits)
    if len(counts) != TICKS * len(LOOPS):
        sys.exit(f"{len(counts)} ticks counted, {TICKS * len(LOOPS)} expected")
    rows = []
    for k, (touch, name) in enumerate(LOOPS):
        part = [t for t, _ in counts[k * TICKS:(k + 1) * TICKS]]
        steps = sorted({s for _, s in counts[k * TICKS:(k + 1) * TICKS]})
        spring, nodes = cycles.STEPS[name]
        i_loops = SPRINGS * costs[spring][0] + NODES * sum(costs[n][0] for n in nodes)
        c_loops = SPRINGS * costs[spring][1] + NODES * sum(costs[n][1] for n in nodes)
        worst = max(part)
        probe = max(t - s for t, s in counts[k * TICKS:(k + 1) * TICKS])
        est = c_loops + 2 * (worst - i_loops) + flash_stalls() + (
            2 * WAIT_STATES * -(-PROXY_BYTES // LINE) if touch == "proxy" else 0)
        rows.append((f"{touch} {name}", min(part), worst, est, steps, probe))
    port = port_calls(hits)
    if "--markdown" in sys.argv:
        print(f"| loop ({NODES} nodes, {SPRINGS} springs) | instructions a step (every one of {TICKS}) "
              f"| probe's touch, most | instructions a tick (fewest, most) "
              f"| QEMU: worst tick of its {QEMU_BUDGET:,}-instruction budget "
              f"| cycles, worst tick (model, flash waits included) | chip: of 1 ms at 168 MHz (model) |")
        print("|---|---:|---:|---:|---:|---:|---:|")
        for name, lo, hi, est, steps, probe in rows:
            st = " or ".join(f"{s:,}" for s in steps)
            print(f"| {name} | {st} | {probe:,} | {lo:,} to {hi:,} | {100 * hi / QEMU_BUDGET:.1f}% | {est:,.0f} "
                  f"| {100 * est / BUDGET:.0f}% |")
        if port:
            print(f"\nThe device port's observer and controller (`Port::output`, once a tick in the probe's "
                  f"touch or the two-rate device loop's): {min(port):,} to {max(port):,} instructions a call "
                  f"over the run's {len(port):,} calls: the four haptic and proxy loops' and the stiff "
                  f"scenarios' probe touches, and the two-rate run's device ticks.")
    else:
        for name, lo, hi, est, steps, _ in rows:
            print(f"{name}: steps of {steps} instructions, {lo} to {hi} a tick ({100 * hi / QEMU_BUDGET:.0f}% of "
                  f"QEMU's budget), about {est:.0f} cycles at worst ({100 * est / BUDGET:.0f}% of 1 ms by the model)")
        if port:
            print(f"port: {min(port)} to {max(port)} instructions a call ({len(port)} calls)")


if __name__ == "__main__":
    main()
