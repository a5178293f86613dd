#!/usr/bin/python3
"""Summary of bench_recognition_peers JSON lines: per dataset and method the top-1 recognition rate
(ADD / ADD-S < 10 % of the diameter), mean detection time per scene per model, and the time ratios
peer / rpk measured in the same run; milk: fitness and ADD of the best detection; model training times."""
import json
import sys
from collections import defaultdict


def main(path):
    runs, models = [], []
    with open(path) as f:
        for line in f:
            d = json.loads(line)
            (runs if d["kind"] == "run" else models).append(d)
    agg = defaultdict(lambda: {"n": 0, "nv": 0, "top1": 0, "t": 0.0, "vis": 0, "found": 0, "dets": 0, "correct": 0, "errors": 0})
    for r in runs:
        a = agg[(r["dataset"], r["method"])]
        a["n"] += 1
        if r["visible"] > 0:  # top-1 rate over runs whose model has a visible instance (> 25 % of its surface)
            a["nv"] += 1
            a["top1"] += bool(r["top1_correct"])
        a["dets"] += r["detections"]
        a["correct"] += r["correct_detections"]
        a["t"] += r["seconds"]
        a["vis"] += r["visible"]
        a["found"] += r["found"]
        a["errors"] += bool(r["error"])
    print("\n| dataset | method | runs | top-1 rate | recall (all detections) | precision | s / scene / model | time / rpk PPF | time / rpk VP |")
    print("|---|---|---|---|---|---|---|---|---|")
    for ds in sorted({k[0] for k in agg}):
        base = {m: agg[(ds, m)]["t"] / agg[(ds, m)]["n"] for m in ("ppf", "vp") if (ds, m) in agg and agg[(ds, m)]["n"]}
        for m in ("vp", "ppf", "ppf_hv", "opencv", "pcl"):
            if (ds, m) not in agg:
                continue
            a = agg[(ds, m)]
            t = a["t"] / a["n"]
            rp = f"{t / base['ppf']:.2f}x" if "ppf" in base and base["ppf"] > 0 else "-"
            rv = f"{t / base['vp']:.2f}x" if "vp" in base and base["vp"] > 0 else "-"
            err = f", {a['errors']} errors" if a["errors"] else ""
            top1 = f"{a['top1'] / a['nv']:.2f} ({a['top1']}/{a['nv']}{err})" if a["nv"] else "-"
            rec = f"{a['found']}/{a['vis']}" if m in ("vp", "ppf", "ppf_hv") else "top-1 only"
            prec = f"{a['correct']}/{a['dets']}" if m in ("vp", "ppf", "ppf_hv") else "-"
            print(f"| {ds} | {m} | {a['n']} | {top1} | {rec} | {prec} | {t:.3f} | {rp} | {rv} |")
    milk = [r for r in runs if r["dataset"] == "milk"]
    if milk:
        print("\n| milk carton | method | fitness (gate 0.025 D) | ADD / D vs identity | s |")
        print("|---|---|---|---|---|")
        for r in milk:
            print(f"| {r['scene']} | {r['method']} | {r['fitness']:.3f} | {r['top1_add_over_d']:.3f} | {r['seconds']:.3f} |")
    print("\n| model | diameter | training s per method |")
    print("|---|---|---|")
    for m in models:
        tr = ", ".join(f"{k[6:]} {v:.2f}" for k, v in sorted(m.items()) if k.startswith("train_"))
        print(f"| {m['model']} | {m['diameter']:.4f} | {tr} |")


if __name__ == "__main__":
    main(sys.argv[1])
