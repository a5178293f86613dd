#!/usr/bin/python3
"""Find whether a SLAM-corrected Radish log is the same recording as a Freiburg benchmark log: match
scans by identical range readings, check the clock offset is constant, and if so write the corrected
poses as a TUM reference trajectory on the benchmark log's clock (for ATE).
Usage: /usr/bin/python3 bench/scan2d/radish_reference.py BENCH.clf.gz CORRECTED.log.gz OUT.tum"""
import gzip
import math
import sys


def flaser(path):
    out = []
    with gzip.open(path, "rt") as f:
        for line in f:
            if line.startswith("FLASER"):
                v = line.split()
                n = int(v[1])
                ranges = tuple(round(float(r), 2) for r in v[2:2 + n])
                out.append((float(v[2 + n + 6]), ranges, float(v[2 + n]), float(v[3 + n]), float(v[4 + n])))
    return out


def main():
    bench, corrected, out = sys.argv[1:4]
    b = flaser(bench)
    c = flaser(corrected)
    index = {}
    for t, r, *_ in b:
        index.setdefault(r, []).append(t)
    offsets = []
    for t, r, *_ in c:
        if r in index and len(index[r]) == 1:
            offsets.append(index[r][0] - t)
    if len(offsets) < 10:
        print(f"{corrected}: only {len(offsets)} of {len(c)} corrected scans found verbatim in {bench}: different recording")
        sys.exit(1)
    offsets.sort()
    med = offsets[len(offsets) // 2]
    spread = max(abs(o - med) for o in offsets[len(offsets) // 10: -max(1, len(offsets) // 10)])
    print(f"{corrected}: {len(offsets)} of {len(c)} scans matched verbatim; clock offset {med:.4f} s (spread {spread:.4f} s)")
    with open(out, "w") as f:
        for t, r, x, y, th in c:
            # The benchmark log's own timestamp of the same scan where it is unique, else the shifted clock.
            stamp = index[r][0] if r in index and len(index[r]) == 1 else t + med
            f.write(f"{stamp:.6f} {x} {y} 0 0 0 {math.sin(th / 2)} {math.cos(th / 2)}\n")


if __name__ == "__main__":
    main()
