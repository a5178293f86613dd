#!/usr/bin/python3
"""Plot rpk scan2d trajectories of each Freiburg log: left, as estimated (TUM files from run_eval.sh);
right, rigidly aligned (`rpk eval ate -o`, files aligned_<log>_<method>.txt) onto the SLAM-corrected Radish
reference of the same recording (ref_<log>.tum from radish_reference.py).
Usage: /usr/bin/python3 bench/scan2d/plot_trajectories.py EVAL_DIR SHARED_DATA OUT_DIR"""
import gzip
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

REFERENCE = {"intel": "intel-corrected.log.gz", "aces": "aces-corrected.log.gz", "fr079": "freiburg-079-corrected.log.gz"}
METHODS = [("odometry", "wheel odometry", "0.6"), ("icp", "ICP", "tab:orange"),
           ("directional+icp", "directional + ICP", "tab:blue"), ("directional+plicp", "directional + PL-ICP", "tab:green")]


def read_tum(path):
    xs, ys = [], []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            v = line.split()
            xs.append(float(v[1]))
            ys.append(float(v[2]))
    return xs, ys


def read_corrected(path):
    xs, ys = [], []
    with gzip.open(path, "rt") as f:
        for line in f:
            if line.startswith("FLASER"):
                v = line.split()
                n = int(v[1])
                xs.append(float(v[2 + n]))
                ys.append(float(v[3 + n]))
    return xs, ys


def main():
    eval_dir, data, out = sys.argv[1], sys.argv[2], sys.argv[3]
    for log, ref in REFERENCE.items():
        fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.6), dpi=72)
        for key, label, colour in METHODS:
            p = os.path.join(eval_dir, f"traj_{log}_{key}.txt")
            if os.path.exists(p):
                x, y = read_tum(p)
                a.plot(x, y, color=colour, lw=0.8, label=label)
        a.set_title(f"{log}: rpk scan2d odometry (start = wheel odometry pose)", fontsize=9)
        a.set_aspect("equal", "datalim")
        a.legend(fontsize=7, loc="best")
        a.set_xlabel("x [m]")
        a.set_ylabel("y [m]")
        rp = os.path.join(eval_dir, f"ref_{log}.tum")
        if os.path.exists(rp):
            x, y = read_tum(rp)
            b.plot(x, y, color="k", lw=1.2, label="corrected reference")
        for key, label, colour in METHODS:
            p = os.path.join(eval_dir, f"aligned_{log}_{key}.txt")
            if os.path.exists(p) and key != "odometry":
                x, y = read_tum(p)
                b.plot(x, y, color=colour, lw=0.7, label=label)
        b.set_title(f"aligned onto {ref} (SLAM-corrected)", fontsize=9)
        b.legend(fontsize=7, loc="best")
        b.set_aspect("equal", "datalim")
        b.set_xlabel("x [m]")
        fig.tight_layout()
        fig.savefig(os.path.join(out, f"scan2d_{log}.png"))
        plt.close(fig)


if __name__ == "__main__":
    main()
