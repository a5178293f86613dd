#!/usr/bin/python3
"""Markdown tables for docs/scan2d.md from the output folder of bench/scan2d/run_eval.sh: the paper's
Tables 1-6 structure (sweep_<log>.json), ATE (ate_<log>_<method>.json), the local-map runs
(eval_<log>_<method>_localmap.json) and the PCL ICP peer (pcl_icp_peer.json, when present).
Usage: /usr/bin/python3 bench/scan2d/make_tables.py OUT_DIR > tables.md"""
import json
import os
import sys

LOGS = ["intel", "aces", "fr079"]


def load(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def main():
    out = sys.argv[1]
    sweeps = {log: load(os.path.join(out, "sweep_%s.json" % log)) for log in LOGS}
    sweeps = {k: v for k, v in sweeps.items() if v}
    p = print
    p("### Table 1 - endpoint matching: line distance threshold x endpoint distance constraint\n")
    p("Mean relation error, translation [m] / rotation [deg], over all relations of each log.\n")
    p("| log | constraint | thr 0.01 m | thr 0.04 m | thr 0.07 m | thr 0.10 m |")
    p("|---|---|---|---|---|---|")
    for log, s in sweeps.items():
        cells = {}
        for r in s["table1_endpoints_threshold_x_constraint"]:
            thr, con = r["label"].split(" x ")
            cells.setdefault(con, {})[thr] = "%.2f / %.1f" % (r["translation_mean_m"], r["rotation_mean_deg"])
        for con, row in cells.items():
            p("| %s | %s | %s |" % (log, con, " | ".join(row.values())))
    p("\n### Table 2 - directional endpoints (distance constraint 2 m): angular constraint\n")
    labels = [r["label"] for r in next(iter(sweeps.values()))["table2_directional_angular_constraint"]]
    p("| log | " + " | ".join(labels) + " |")
    p("|---|" + "---|" * len(labels))
    for log, s in sweeps.items():
        p("| %s | %s |" % (log, " | ".join("%.2f / %.1f" % (r["translation_mean_m"], r["rotation_mean_deg"])
                                            for r in s["table2_directional_angular_constraint"])))
    p("\n### Tables 3 + 5 - methods: relation error over all relations (mean ± std), ATE against the corrected log\n")
    for log, s in sweeps.items():
        p("\n**%s** (%d scans, %d relations)\n" % (log, s["scans"], s["table3_methods"][0]["relations_used"]))
        p("| method | translation [m] | rotation [deg] | ATE RMSE [m] | fallbacks |")
        p("|---|---|---|---|---|")
        for r in s["table3_methods"]:
            ate = load(os.path.join(out, "ate_%s_%s.json" % (log, r["label"])))
            ate_s = "%.2f" % ate["translation_m"]["rmse"] if ate else "-"
            p("| %s | %.3f ± %.3f | %.2f ± %.2f | %s | %d |" % (r["label"], r["translation_mean_m"], r["translation_std_m"],
                                                              r["rotation_mean_deg"], r["rotation_std_deg"], ate_s, r["fallbacks"]))
    methods = [r["label"] for r in next(iter(sweeps.values()))["table3_methods"]]
    p("\n### Table 4 - adjacent frames: relations less than 1 s apart (mean)\n")
    p("| method | " + " | ".join("%s [m] / [deg]" % log for log in sweeps) + " |")
    p("|---|" + "---|" * len(sweeps))
    for i, m in enumerate(methods):
        p("| %s | %s |" % (m, " | ".join("%.4f / %.3f" % (s["table3_methods"][i]["adjacent_translation_mean_m"],
                                                           s["table3_methods"][i]["adjacent_rotation_mean_deg"])
                                          for s in sweeps.values())))
    p("\n### Table 6 - median time per scan (features + match + keyframe upkeep), full-log runs [ms]\n")
    p("| method | " + " | ".join(sweeps) + " |")
    p("|---|" + "---|" * len(sweeps))
    for i, m in enumerate(methods):
        p("| %s | %s |" % (m, " | ".join("%.3f" % s["table3_methods"][i]["median_ms_per_scan"] for s in sweeps.values())))
    p("\n### Local map (ICP against the last 5 keyframes, `--local-map`): relation error mean ± std\n")
    p("| method | " + " | ".join(sweeps) + " |")
    p("|---|" + "---|" * len(sweeps))
    for m in ["icp", "directional+icp", "directional+plicp"]:
        cells = []
        for log in sweeps:
            e = load(os.path.join(out, "eval_%s_%s_localmap.json" % (log, m)))
            cells.append("-" if not e else "%.3f ± %.3f m / %.2f ± %.2f°" % (
                e["translation_m"]["mean"], e["translation_m"]["std"], e["rotation_deg"]["mean"], e["rotation_deg"]["std"]))
        p("| %s | %s |" % (m, " | ".join(cells)))
    peer = load(os.path.join(out, "pcl_icp_peer.json"))
    if peer:
        p("\n### Side by side with PCL %s ICP (same scan pairs, same guess, one thread)\n" % peer["pcl_version"])
        p("| log | beams | pairs | method | translation [m] | rotation [deg] | median [ms] | mean [ms] |")
        p("|---|---|---|---|---|---|---|---|")
        for e in peer["pcl_icp_peer"]:
            for m in e["methods"]:
                t = "-" if m["method"] == "odometry" else "%.3f" % m["median_ms"]
                tm = "-" if m["method"] == "odometry" else "%.3f" % m["mean_ms"]
                p("| %s | %d | %d | %s | %.4f | %.3f | %s | %s |" % (e["log"], e["beams"], e["pairs"], m["method"],
                                                                   m["trans_mean_m"], m["rot_mean_deg"], t, tm))
        p("\nTime ratio PCL / rpk directional+ICP (medians): " +
          ", ".join("%s %.1fx" % (e["log"], e["pcl_over_rpk_directional_icp_time"]) for e in peer["pcl_icp_peer"]) + ".")


if __name__ == "__main__":
    main()
