#!/usr/bin/env python3
"""Pairs the firmware's `count ...` lines with the plugin's marker hits, in order, and prints
one line a counted call, in the format fit.py reads:

    python3 pair.py FIRMWARE_OUTPUT HITS

    instructions mesh NAME nodes N springs S METHOD FIRST then SECOND
    instructions haptic step|tick nodes N springs S METHOD COUNT
    instructions stiff step nodes N springs S tetrahedra T METHOD FIRST then SECOND

The markers' own instructions are taken off every count: the firmware's first counted call
is empty (`count empty`, the markers back to back)."""
import sys


def hits(path):
    """(marker index, instructions before it) of every line of a plugin's hits file."""
    for line in open(path):
        f = line.split()
        if f[0] == "hit":
            yield int(f[1]), int(f[2])


def regions(path):
    """Instructions from each hit of marker 0 to the next of marker 1."""
    counts, start = [], None
    for marker, n in hits(path):
        if marker == 0:
            start = n
        elif start is not None:
            counts.append(n - start)
            start = None
    return counts


def main():
    labels = [l.split()[1:] for l in open(sys.argv[1]) if l.startswith("count ")]
    counts = regions(sys.argv[2])
    if len(labels) != len(counts):
        sys.exit(f"{len(labels)} counted calls named, {len(counts)} counted")
    if labels[0] != ["empty"]:
        sys.exit("the first counted call must be the empty one")
    empty = counts[0]
    mesh = {}
    for label, n in zip(labels[1:], counts[1:]):
        n -= empty
        if label[0] in ("mesh", "stiff"):
            mesh.setdefault(tuple(label[:-2]), []).append(n)
        else:
            print("instructions haptic " + " ".join(label[1:]) + f" {n}")
    for label, ns in mesh.items():
        print("instructions " + " ".join(label) + f" {ns[0]} then {ns[-1]}")


if __name__ == "__main__":
    main()
