#!/usr/bin/python3
"""Summarize rpk vs Open3D registration runs (JSON lines from bench_registration_pairs and
open3d_registration.py): per method the median time of each peer, the median per-pair time ratio
(Open3D / rpk), median errors against ground truth, and success rates of the global methods
(success = rotation error < 5 deg and translation error < 1 cm)."""
import json
import statistics as st
import sys
from collections import defaultdict


def load(path):
    return [json.loads(line) for line in open(path) if line.strip()]


def main(rpk_path, peer_path, pairs_path=None):
    rows = load(rpk_path) + load(peer_path)
    overlap = {}
    if pairs_path:
        overlap = {p["name"]: p["overlap"] for p in json.load(open(pairs_path))["pairs"]}
    by = defaultdict(dict)  # (method, pair) -> peer -> row
    for r in rows:
        if r["kind"] == "icp_breakdown":
            continue
        by[(r["method"], r["pair"])][r["peer"]] = r
    methods = sorted({m for m, _ in by})
    print(f"{'method':<16}{'pairs':>6}{'rpk med s':>11}{'o3d med s':>11}{'o3d/rpk':>9}"
          f"{'rpk rot°':>10}{'o3d rot°':>10}{'rpk t mm':>10}{'o3d t mm':>10}{'rpk ok':>8}{'o3d ok':>8}")
    for m in methods:
        both = [v for (mm, _), v in by.items() if mm == m and "rpk" in v and "open3d" in v]
        if not both:
            continue
        a = [v["rpk"] for v in both]
        b = [v["open3d"] for v in both]
        ratio = st.median(y["seconds"] / x["seconds"] for x, y in zip(a, b) if x["seconds"] > 0)
        line = f"{m:<16}{len(both):>6}{st.median(x['seconds'] for x in a):>11.4f}{st.median(x['seconds'] for x in b):>11.4f}{ratio:>9.2f}"
        if "rot_err_deg" in a[0]:
            ok = lambda r: r["rot_err_deg"] < 5.0 and r["trans_err"] < 0.01
            line += (f"{st.median(x['rot_err_deg'] for x in a):>10.3f}{st.median(x['rot_err_deg'] for x in b):>10.3f}"
                     f"{1e3 * st.median(x['trans_err'] for x in a):>10.2f}{1e3 * st.median(x['trans_err'] for x in b):>10.2f}"
                     f"{sum(map(ok, a)):>5}/{len(a):<3}{sum(map(ok, b)):>4}/{len(b):<3}")
        print(line)
    if overlap:
        print("\nglobal success on hard pairs (30-50 % overlap, any initial rotation):")
        for m in ("ransac", "fgr"):
            hard = [v for (mm, p), v in by.items() if mm == m and overlap.get(p, 1.0) < 0.5 and "rpk" in v and "open3d" in v]
            ok = lambda r: r["rot_err_deg"] < 5.0 and r["trans_err"] < 0.01
            if hard:
                print(f"  {m:<8} rpk {sum(ok(v['rpk']) for v in hard)}/{len(hard)}   open3d {sum(ok(v['open3d']) for v in hard)}/{len(hard)}")


if __name__ == "__main__":
    main(*sys.argv[1:4])
