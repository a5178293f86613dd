#!/usr/bin/python3
"""Merges the foundation benchmark JSON of bench/run_all.sh into markdown tables in bench/BENCHMARK.md.

Inputs (in --results): foundation_rpk_t<T>_r<R>.json (Google Benchmark, median aggregates),
foundation_open3d_t<T>_r<R>.json and foundation_pcl_t<T>_r<R>.json (bench/peers/*), foundation_inputs.json.
Each cell is the median over rounds of the per-round median; ratios are peer time / rpk time (> 1: rpk is
faster). Only the text between <!-- BEGIN foundation --> and <!-- END foundation --> is rewritten; other
areas own their own marked sections of the same file.
"""
import argparse
import datetime
import glob
import json
import os
import re
import statistics
import subprocess
import sys

KERNELS = [
    ("read_ply", "binary PLY read"),
    ("read_pcd", "binary PCD read"),
    ("kdtree_build", "k-d tree build"),
    ("knn30", "30-NN of every point"),
    ("voxel", "voxel downsampling"),
    ("normals", "normals (k = 30)"),
]
TOOLS = ["rpk", "open3d", "pcl"]
TOOL_NAMES = {"rpk": "rpk", "open3d": "Open3D", "pcl": "PCL"}
# Issue 2: at least 2x faster than Open3D and 3x faster than PCL on normals and downsampling, and not
# slower than either anywhere.
GOALS = {"normals": {"open3d": 2.0, "pcl": 3.0}, "voxel": {"open3d": 2.0, "pcl": 3.0}}
SECTION = "foundation"


def load_rpk(path, cells):
    """Google Benchmark JSON: one entry per repetition (run_type "iteration"); the median is taken here."""
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    runs = {}
    for b in doc.get("benchmarks", []):
        if b.get("run_type", "iteration") != "iteration" or b.get("error_occurred"):
            continue
        m = re.match(r"([^/]+)/([^/]+)/threads:(\d+)", b["run_name"])
        if not m:
            continue
        scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b.get("time_unit", "ns")]
        run = runs.setdefault((m.group(1), m.group(2), int(m.group(3))), {"seconds": [], "cpu": [], "output_size": 0})
        run["seconds"].append(b["real_time"] * scale)
        run["cpu"].append(b["cpu_time"] * scale)  # process CPU time (MeasureProcessCPUTime)
        run["output_size"] = int(b.get("output_size", 0))
    for (name, kernel, threads), run in runs.items():
        add(cells, name, kernel, threads, "rpk", statistics.median(run["seconds"]), statistics.median(run["cpu"]),
            run["output_size"])
    return len(next(iter(runs.values()))["seconds"]) if runs else 0


def load_peer(path, cells):
    with open(path, encoding="utf-8") as f:
        doc = json.load(f)
    for r in doc["results"]:
        add(cells, r["input"], r["kernel"], int(r["threads"]), doc["tool"], r["median_s"], r.get("cpu_median_s"),
            int(r["output_size"]))
    return doc["tool"], doc.get("version", "?")


def add(cells, name, kernel, threads, tool, seconds, cpu_seconds, output_size):
    cell = cells.setdefault((name, kernel, threads), {}).setdefault(tool, {"seconds": [], "cpu": [], "output_size": 0})
    cell["seconds"].append(seconds)
    if cpu_seconds is not None:
        cell["cpu"].append(cpu_seconds)
    cell["output_size"] = output_size


def fmt_ms(seconds):
    ms = seconds * 1e3
    return f"{ms:.0f}" if ms >= 100 else f"{ms:.1f}" if ms >= 10 else f"{ms:.2f}"


def machine(repo):
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        commit = subprocess.run(["git", "-C", repo, "rev-parse", "--short", "HEAD"], capture_output=True,
                                text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", repo, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=True).stdout.strip()
        if dirty:
            commit += " (with uncommitted changes)"
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    return cpu, os.cpu_count(), commit


def cpu_table(cells, name, threads_all):
    """Process CPU time (all threads) of the same runs: less disturbed by other load on a shared machine."""
    lines = ["Process CPU time of the same runs (all threads; less disturbed by other load on a shared machine):", "",
             "| kernel | threads | rpk [ms] | Open3D [ms] | PCL [ms] | Open3D / rpk | PCL / rpk |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for kernel, label in KERNELS:
        for threads in threads_all:
            cell = cells.get((name, kernel, threads))
            if not cell:
                continue
            med = {t: statistics.median(cell[t]["cpu"]) for t in TOOLS if t in cell and cell[t]["cpu"]}
            row = [label, str(threads)] + [fmt_ms(med[t]) if t in med else "-" for t in TOOLS]
            for peer in ("open3d", "pcl"):
                row.append(f"{med[peer] / med['rpk']:.2f}x" if "rpk" in med and peer in med and med["rpk"] > 0 else "-")
            lines.append("| " + " | ".join(row) + " |")
    return lines + [""]


def build_section(cells, versions, inputs, repo, rounds, reps):
    cpu, ncpu, commit = machine(repo)
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    lines = [
        "## Foundation: I/O, k-d tree, voxel downsampling, normals",
        "",
        f"Measured {date} on {ncpu} x {cpu} (`nproc` = {ncpu}), commit `{commit}`, by `make bench`. "
        f"Peers: Open3D {versions.get('open3d', 'not run')} (Debian python3-open3d), "
        f"PCL {versions.get('pcl', 'not run')} (Debian libpcl-dev). "
        f"Each cell: median over {rounds} interleaved round(s) of the median of {reps} timed runs after one "
        "warm-up run, in milliseconds of wall-clock time; ratio = peer time / rpk time (above 1: rpk is faster). "
        "The machine is shared, so read the ratios, not the absolute times (DESIGN rule 10).",
        "",
    ]
    misses = []
    for name in sorted({k[0] for k in cells}, key=lambda n: (n != "generated", n)):
        meta = inputs.get(name, {})
        info = meta.get("info", {})
        desc = meta.get("source", name)
        lines += [f"### Input `{name}`: {desc}", "",
                  f"{format(info['points'], ',') if 'points' in info else '?'} points, bounding-box diagonal {info.get('diagonal', '?')} m, "
                  f"voxel size {meta.get('voxel', '?')} m; files written by rpk's binary PLY / PCD writers.", "",
                  "| kernel | threads | rpk [ms] | Open3D [ms] | PCL [ms] | Open3D / rpk | PCL / rpk "
                  "| output size rpk / Open3D / PCL | goal |",
                  "|---|---:|---:|---:|---:|---:|---:|---|---|"]
        threads_all = sorted({k[2] for k in cells if k[0] == name})
        for kernel, label in KERNELS:
            for threads in threads_all:
                cell = cells.get((name, kernel, threads))
                if not cell:
                    continue
                med = {t: statistics.median(cell[t]["seconds"]) for t in TOOLS if t in cell}
                row = [label, str(threads)] + [fmt_ms(med[t]) if t in med else "-" for t in TOOLS]
                goal_notes = []
                for peer in ("open3d", "pcl"):
                    if "rpk" in med and peer in med:
                        ratio = med[peer] / med["rpk"]
                        row.append(f"{ratio:.2f}x")
                        need = GOALS.get(kernel, {}).get(peer, 1.0)
                        if ratio < need:
                            goal_notes.append(f"{TOOL_NAMES[peer]} {ratio:.2f}x < {need:g}x")
                    else:
                        row.append("-")
                row.append(" / ".join(str(cell[t]["output_size"]) if t in cell else "-" for t in TOOLS))
                if "rpk" not in med or len(med) < 2:
                    row.append("-")
                else:
                    row.append("missed: " + ", ".join(goal_notes) if goal_notes else "met")
                if goal_notes:
                    misses.append(f"`{name}` {label}, {threads} thread(s): " + ", ".join(goal_notes))
                lines.append("| " + " | ".join(row) + " |")
        lines.append("")
        lines += cpu_table(cells, name, threads_all)
    lines += ["Goal (issue 2): rpk at least 2x faster than Open3D and 3x faster than PCL on normals and "
              "voxel downsampling, and not slower than either anywhere (the goal column applies 1x elsewhere).", ""]
    if misses:
        lines += ["Missed in this run:", ""] + [f"- {m}" for m in misses] + [""]
    else:
        lines += ["All goals met in this run.", ""]
    lines += [
        "What each tool runs (bench/foundation/bench_foundation.cpp, bench/peers/open3d_foundation.py, "
        "bench/peers/pcl_foundation.cpp):",
        "",
        "- read: `rpk::io::read_point_cloud` / `o3d.io.read_point_cloud` / `pcl::io::loadPLYFile`, "
        "`pcl::io::loadPCDFile` into `PointXYZ`; files are in the page cache (warm-up run), so this measures "
        "parsing, not the disk. Single-threaded in all three.",
        "- k-d tree build and 30-NN: `rpk::KdTree` + `knn_batch` / `o3d.core.nns.NearestNeighborSearch` "
        "`knn_index` + `knn_search` (one batched call) / `pcl::KdTreeFLANN` + `nearestKSearch` in an OpenMP "
        "loop over the points; all three store the 30 indices and squared distances of every point.",
        "- voxel downsampling: centroid per voxel: `rpk::voxel_downsample` / `voxel_down_sample` / "
        "`pcl::VoxelGrid`. Output sizes differ slightly because the grids have different origins "
        "(Open3D's grid starts at the bounding-box minimum; rpk and PCL use floor(p / voxel), PCL in float "
        "arithmetic, so a few boundary points fall into neighbouring voxels).",
        "- normals, k = 30, including each tool's own k-d tree build: `rpk::estimate_normals` (oriented toward "
        "the origin, with curvature) / `estimate_normals(KDTreeSearchParamKNN(30))` (no orientation, no curvature) / "
        "`pcl::NormalEstimationOMP(threads)` (oriented toward the origin, with curvature).",
        "- threads: rpk `num_threads`; Open3D `OMP_NUM_THREADS`; PCL OpenMP thread count. One-thread runs of all "
        "three are pinned to CPU 0 with `taskset` (Open3D's tensor k-NN runs on TBB, which follows the affinity "
        "mask). Kernels that are single-threaded in a tool show the same work at both thread counts.",
        "",
    ]
    return "\n".join(lines)


HEADER = """# rpk benchmarks

Every table here is written by `make bench` (bench/run_all.sh). Rules (DESIGN rule 10): the same input files,
the same run, the same thread count for rpk and its peers (Open3D, PCL, OpenCV); medians of repeated runs;
timings are quoted as ratios to a peer measured in that run, never as absolute promises.

## How to reproduce

```
make bench                      # installs packages, builds build-bench/ with -DRPK_BUILD_BENCH=ON -DRPK_WITH_PEERS=ON,
                                # runs bench/run_all.sh build-bench and rewrites this file
bash bench/run_all.sh BUILD     # the same with an existing build folder that has the benchmark targets
RPK_BENCH_REPS=3 RPK_BENCH_ROUNDS=1 RPK_BENCH_POINTS=200000 bash bench/run_all.sh BUILD   # a quicker run
```

Inputs and raw JSON go to bench/out/ (not committed). The foundation inputs are a generated 1M-point cloud
(bench/foundation/make_inputs.cpp: a 10 m room with spheres, cylinders and tilted planes, 5 mm noise, fixed
seed) and the largest real scan in ../shared/data when present (a 640 x 480 Kinect frame of pcl_test_data),
both written as binary PLY and binary PCD by rpk's writers so that all tools read the same bytes. Run it on
an otherwise idle machine for stable numbers; the Open3D peer needs `/usr/bin/python3` with python3-open3d.

"""


def rewrite(markdown_path, section_text):
    begin, end = f"<!-- BEGIN {SECTION} -->", f"<!-- END {SECTION} -->"
    block = f"{begin}\n{section_text}\n{end}"
    if os.path.exists(markdown_path):
        with open(markdown_path, encoding="utf-8") as f:
            text = f.read()
    else:
        text = HEADER
    pattern = re.compile(re.escape(begin) + r".*?" + re.escape(end), re.S)
    if pattern.search(text):
        text = pattern.sub(lambda _: block, text, count=1)
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    tmp = markdown_path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, markdown_path)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", required=True, help="folder with the foundation_*.json files")
    parser.add_argument("--markdown", required=True, help="BENCHMARK.md to update")
    parser.add_argument("--repo", default=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    args = parser.parse_args()

    cells, versions, rounds, reps = {}, {}, set(), set()
    for path in sorted(glob.glob(os.path.join(args.results, "foundation_*_t*_r*.json"))):
        m = re.search(r"foundation_(\w+?)_t(\d+)_r(\d+)\.json$", path)
        if not m:
            continue
        rounds.add(int(m.group(3)))
        if m.group(1) == "rpk":
            reps.add(load_rpk(path, cells))
        else:
            tool, version = load_peer(path, cells)
            versions[tool] = version
            with open(path, encoding="utf-8") as f:
                reps.update(len(r["seconds"]) for r in json.load(f)["results"])
    if not cells:
        print(f"make_tables.py: no foundation_*.json results in {args.results}", file=sys.stderr)
        return 1
    inputs = {}
    meta_path = os.path.join(args.results, "foundation_inputs.json")
    if os.path.exists(meta_path):
        with open(meta_path, encoding="utf-8") as f:
            inputs = json.load(f)
    section = build_section(cells, versions, inputs, args.repo, len(rounds),
                            "/".join(str(r) for r in sorted(reps)) or "?")
    rewrite(args.markdown, section)
    print(section)
    return 0


if __name__ == "__main__":
    sys.exit(main())
