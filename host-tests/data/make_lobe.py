"""Writes lobe.smesh: the closed surface of a kidney-like lobe (half-axes 4 x 2.5 x 1.6 cm,
indented on one side), for TetGen. Run once; the tetrahedral meshes beside it came from

    python3 make_lobe.py && tetgen -pq1.4a2e-6 lobe.smesh
    python3 make_lobe.py 8 14 lobe_coarse.smesh && tetgen -pYq1.6/15a3e-7 lobe_coarse.smesh

with Debian's tetgen 1.5.0-5 (TetGen 1.5, Hang Si), giving lobe.1.node and lobe.1.ele (840
nodes) and lobe_coarse.1.node and .ele (139 nodes, sized for a 1 kHz loop on a Cortex-M4F).
The arguments are the rings from pole to pole, the points around a ring and the output file.
"""
import math
import sys

A, B, C = 0.04, 0.025, 0.016  # half-axes (m)
N_THETA, N_PHI = (int(a) for a in sys.argv[1:3]) if len(sys.argv) > 2 else (10, 18)
OUT = sys.argv[3] if len(sys.argv) > 3 else "lobe.smesh"

verts = [(0.0, 0.0, C)]
for i in range(1, N_THETA):
    t = math.pi * i / N_THETA
    for j in range(N_PHI):
        p = 2 * math.pi * j / N_PHI
        dent = 0.35 * math.exp(-((p - math.pi) / 0.7) ** 2)  # the hilum-like indentation
        r = 1.0 - dent * math.sin(t) ** 2
        verts.append((A * math.sin(t) * math.cos(p) * r, B * math.sin(t) * math.sin(p), C * math.cos(t)))
verts.append((0.0, 0.0, -C))
top, bottom = 0, len(verts) - 1
ring = lambda i, j: 1 + (i - 1) * N_PHI + (j % N_PHI)
tris = []
for j in range(N_PHI):
    tris.append((top, ring(1, j), ring(1, j + 1)))
    tris.append((bottom, ring(N_THETA - 1, j + 1), ring(N_THETA - 1, j)))
for i in range(1, N_THETA - 1):
    for j in range(N_PHI):
        a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1)
        tris += [(a, c, b), (b, c, d)]
with open(OUT, "w") as f:
    f.write(f"# kidney-like lobe surface, written by make_lobe.py\n{len(verts)} 3 0 0\n")
    for k, (x, y, z) in enumerate(verts):
        f.write(f"{k} {x:.6f} {y:.6f} {z:.6f}\n")
    f.write(f"{len(tris)} 0\n")
    for t in tris:
        f.write(f"3 {t[0]} {t[1]} {t[2]}\n")
    f.write("0\n0\n")
