#!/usr/bin/python3
"""Recognition rate against occlusion from `rpk recognize eval -o eval.json` (per-instance records).

Visibility is sim's fraction of the whole surface the scanner sees; one view shows at most about half,
so the x axis is visibility / 0.5 ("fraction of what one view can show", clipped to 1) and occlusion is
1 minus that. Usage: plot_occlusion.py eval.json [more.json ...] -o occlusion.png [--label NAME ...]
"""
import argparse
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rates(records, edges):
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = [r for r in records if lo <= min(1.0, r["visibility"] / 0.5) < hi or (hi == edges[-1] and min(1.0, r["visibility"] / 0.5) == hi)]
        n = len(sel)
        out.append((0.5 * (lo + hi), sum(1 for r in sel if r["found"]) / n if n else None, n))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("inputs", nargs="+")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--label", action="append", default=[])
    ap.add_argument("--bins", type=int, default=10)
    a = ap.parse_args()
    edges = [i / a.bins for i in range(a.bins + 1)]
    fig, ax = plt.subplots(figsize=(6, 4))
    for k, path in enumerate(a.inputs):
        with open(path) as f:
            d = json.load(f)
        recs = d.get("instance_records", [])
        pts = [(1.0 - x, y, n) for x, y, n in rates(recs, edges) if y is not None]
        label = a.label[k] if k < len(a.label) else path
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=f"{label} ({len(recs)} instances)")
        for x, y, n in pts:
            ax.annotate(str(n), (x, y), textcoords="offset points", xytext=(0, 5), ha="center", fontsize=7)
    ax.axvline(0.5, color="grey", ls=":", lw=1)
    ax.set_xlabel("occlusion (1 - visible share of what one view can show)")
    ax.set_ylabel("recognition rate (ADD/ADD-S < 10 % D)")
    ax.set_ylim(-0.02, 1.05)
    ax.set_xlim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.output, dpi=120)


if __name__ == "__main__":
    main()
