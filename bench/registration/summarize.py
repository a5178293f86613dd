#!/usr/bin/python3
"""Summarize the registration benchmark (JSON lines of bench_registration_pairs, open3d_registration.py
and rpk_peer_pcl_registration, possibly several repetitions of each):

  summarize.py PAIRS.json FILE.jsonl [FILE.jsonl ...]

Per (method, pair, peer) the median time over repetitions is taken; per method the table gives the
median over pairs of each peer's time, the median per-pair ratio peer / rpk (> 1: rpk is faster), median
rotation / translation errors against ground truth, and success counts (rotation error < 5 deg and
translation error < 1 cm). Then global success on the hard pairs (30-50 % overlap)."""
import json
import statistics as st
import sys
from collections import defaultdict

KNOWN = ("open3d", "pcl")  # column order; any other peer name (e.g. an older rpk build) follows


def ok(r):
    return r["rot_err_deg"] < 5.0 and r["trans_err"] < 0.01


def main(pairs_path, *paths):
    overlap = {p["name"]: p["overlap"] for p in json.load(open(pairs_path))["pairs"]}
    runs = defaultdict(list)  # (method, pair, peer) -> rows
    for path in paths:
        for line in open(path):
            if line.strip():
                r = json.loads(line)
                if r["kind"] != "icp_breakdown":
                    runs[(r["method"], r["pair"], r["peer"])].append(r)
    by = defaultdict(dict)  # (method, pair) -> peer -> row with the median time
    for (m, p, peer), rows in runs.items():
        row = dict(rows[0])
        row["seconds"] = st.median(x["seconds"] for x in rows)
        row["reps"] = len(rows)
        by[(m, p)][peer] = row
    methods = sorted({m for m, _ in by})
    seen = {peer for v in by.values() for peer in v} - {"rpk"}
    others = [p for p in KNOWN if p in seen] + sorted(seen - set(KNOWN))
    peers = ["rpk"] + others
    names = " / ".join(peers)
    print("| method | pairs | reps | rpk [s] | " + " | ".join(f"{p} [s] | {p} / rpk" for p in others) +
          f" | rot err {names} [deg] | t err {names} [mm] | success {names} |")
    print("|---" * (4 + 2 * len(others) + 3) + "|")
    for m in methods:
        cells = [v for (mm, _), v in by.items() if mm == m and "rpk" in v]
        if not cells:
            continue
        line = f"| {m} | {len(cells)} | {st.median(v['rpk']['reps'] for v in cells):.0f} | {st.median(v['rpk']['seconds'] for v in cells):.4f}"
        for peer in others:
            both = [v for v in cells if peer in v]
            if both:
                ratio = st.median(v[peer]["seconds"] / v["rpk"]["seconds"] for v in both if v["rpk"]["seconds"] > 0)
                line += f" | {st.median(v[peer]['seconds'] for v in both):.4f} | {ratio:.2f}"
            else:
                line += " | | "
        if "rot_err_deg" in cells[0]["rpk"]:
            errs, terrs, succ = [], [], []
            for peer in peers:
                rows = [v[peer] for v in cells if peer in v]
                errs.append(f"{st.median(r['rot_err_deg'] for r in rows):.3f}" if rows else "-")
                terrs.append(f"{1e3 * st.median(r['trans_err'] for r in rows):.2f}" if rows else "-")
                succ.append(f"{sum(map(ok, rows))}/{len(rows)}" if rows else "-")
            line += f" | {' / '.join(errs)} | {' / '.join(terrs)} | {' / '.join(succ)} |"
        else:
            line += " | | | |"
        print(line)
    print("\nglobal success on hard pairs (30-50 % overlap, any initial rotation):")
    for m in ("ransac", "fgr"):
        hard = [v for (mm, p), v in by.items() if mm == m and overlap.get(p, 1.0) < 0.5 and "rpk" in v]
        if hard:
            parts = [f"{peer} {sum(ok(v[peer]) for v in hard if peer in v)}/{sum(1 for v in hard if peer in v)}" for peer in peers
                     if any(peer in v for v in hard)]
            print(f"  {m:<8} " + "   ".join(parts))


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(*sys.argv[1:])
