#!/usr/bin/env python3
"""Fits instructions = a springs + b nodes + c per integrator, by least squares, over the
firmware's `instructions mesh ...` lines (read from a file or stdin):

    python3 fit.py target/instructions.txt [--markdown]

Prints a, b, c and the largest residual for each integrator."""
import sys


def solve3(m, v):
    """Solves the 3 x 3 system m x = v by Cramer's rule."""
    def det(a):
        return (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
                - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
                + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
    d = det(m)
    out = []
    for k in range(3):
        mk = [row[:] for row in m]
        for r in range(3):
            mk[r][k] = v[r]
        out.append(det(mk) / d)
    return out


def fits(lines, kind="mesh"):
    rows = {}
    for line in lines:
        f = line.split()
        if len(f) < 10 or f[0] != "instructions" or f[1] != kind:
            continue
        nodes, springs, name, count = int(f[4]), int(f[6]), f[7], int(f[8])
        rows.setdefault(name, []).append((springs, nodes, count))
    result = {}
    for name, pts in rows.items():
        m = [[0.0] * 3 for _ in range(3)]
        v = [0.0] * 3
        for s, n, y in pts:
            x = (s, n, 1.0)
            for r in range(3):
                v[r] += x[r] * y
                for c in range(3):
                    m[r][c] += x[r] * x[c]
        a, b, c = solve3(m, v)
        worst = max(abs(a * s + b * n + c - y) for s, n, y in pts)
        result[name] = (a, b, c, worst, len(pts))
    return result


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    kind = next((a.split("=", 1)[1] for a in sys.argv[1:] if a.startswith("--kind=")), "mesh")
    lines = open(args[0]).read().splitlines() if args else sys.stdin.read().splitlines()
    result = fits(lines, kind)
    if "--markdown" in sys.argv:
        print("| step | meshes | a (per spring) | b (per node) | c | largest residual |")
        print("|---|---:|---:|---:|---:|---:|")
        for name, (a, b, c, worst, k) in result.items():
            print(f"| {name} | {k} | {a:.1f} | {b:.1f} | {c:.0f} | {worst:.0f} |")
    else:
        for name, (a, b, c, worst, k) in result.items():
            print(f"{name}: {a:.2f} per spring, {b:.2f} per node, {c:.0f} per step "
                  f"(over {k} meshes, largest residual {worst:.0f})")


if __name__ == "__main__":
    main()
