#!/usr/bin/python3
"""Open3D peer for the foundation benchmarks (bench/BENCHMARK.md).

Times, on the same files as bench/foundation/bench_foundation.cpp, with Open3D (Debian python3-open3d):
  read_ply, read_pcd  o3d.io.read_point_cloud
  kdtree_build        o3d.core.nns.NearestNeighborSearch(points).knn_index()   (nanoflann inside)
  knn30               knn_search(points, 30) on that index: 30 neighbours of every point, one batched call
  voxel               PointCloud.voxel_down_sample (centroid per voxel)
  normals             PointCloud.estimate_normals(KDTreeSearchParamKNN(30)), its own k-d tree
Each kernel runs once untimed, then --reps times with time.perf_counter (wall clock) and time.process_time
(CPU time of all threads); medians go to JSON.

The thread count is set by the caller, per process: OMP_NUM_THREADS (legacy kernels use OpenMP) and, for
one thread, `taskset -c 0` (the tensor NNS uses TBB, which follows the CPU affinity mask). --threads only
labels the results. Run with /usr/bin/python3 (Debian's Python, where open3d is installed).
"""
import argparse
import json
import statistics
import sys
import time

import numpy as np
import open3d as o3d

KERNELS = ["read_ply", "read_pcd", "kdtree_build", "knn30", "voxel", "normals"]


def time_kernel(name, kernel, threads, reps, body, setup=None):
    """Warm-up run, then `reps` timed runs of body(state); setup() (untimed) makes a fresh state per run."""
    state = setup() if setup else None
    out = body(state)
    seconds, cpu_seconds = [], []
    for _ in range(reps):
        state = setup() if setup else None
        c0 = time.process_time()
        t0 = time.perf_counter()
        out = body(state)
        seconds.append(time.perf_counter() - t0)
        cpu_seconds.append(time.process_time() - c0)
    med = statistics.median(seconds)
    print(f"open3d {name:<10} {kernel:<13} threads={threads} median {med:.4f} s (out {out})", file=sys.stderr)
    return {"input": name, "kernel": kernel, "threads": threads, "median_s": med,
            "cpu_median_s": statistics.median(cpu_seconds), "output_size": int(out),
            "seconds": seconds}


def read_cloud(path):
    cloud = o3d.io.read_point_cloud(path)
    if len(cloud.points) == 0:
        raise RuntimeError(f"open3d: no points read from {path}")
    return cloud


def run_input(name, ply, pcd, voxel, threads, reps, kernels):
    results = []
    cloud = read_cloud(pcd)
    points = o3d.core.Tensor(np.asarray(cloud.points, dtype=np.float32))

    def want(k):
        return not kernels or k in kernels

    if want("read_ply"):
        results.append(time_kernel(name, "read_ply", threads, reps, lambda _: len(read_cloud(ply).points)))
    if want("read_pcd"):
        results.append(time_kernel(name, "read_pcd", threads, reps, lambda _: len(read_cloud(pcd).points)))
    if want("kdtree_build"):
        def build(_):
            index = o3d.core.nns.NearestNeighborSearch(points)
            if not index.knn_index():
                raise RuntimeError("open3d: knn_index failed")
            return points.shape[0]
        results.append(time_kernel(name, "kdtree_build", threads, reps, build))
    if want("knn30"):
        index = o3d.core.nns.NearestNeighborSearch(points)
        index.knn_index()

        def knn(_):
            indices, _sq = index.knn_search(points, 30)
            return indices.shape[0]
        results.append(time_kernel(name, "knn30", threads, reps, knn))
    if want("voxel"):
        results.append(time_kernel(name, "voxel", threads, reps,
                                   lambda _: len(cloud.voxel_down_sample(voxel).points)))
    if want("normals"):
        def fresh_copy():
            # Without normals: Open3D would otherwise orient new normals toward the old ones (extra work).
            copy = o3d.geometry.PointCloud(cloud)
            copy.normals = o3d.utility.Vector3dVector()
            return copy

        def normals(c):
            c.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(30))
            return len(c.normals)
        results.append(time_kernel(name, "normals", threads, reps, normals, setup=fresh_copy))
    return results


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--input", nargs=4, action="append", metavar=("NAME", "PLY", "PCD", "VOXEL"),
                        required=True, help="input name, binary PLY, binary PCD, voxel size [m]")
    parser.add_argument("--threads", type=int, required=True, help="thread count this process runs with (label)")
    parser.add_argument("--reps", type=int, default=5)
    parser.add_argument("--kernels", default="", help="comma-separated subset of " + ",".join(KERNELS))
    parser.add_argument("--out", default="", help="JSON output file (default stdout)")
    args = parser.parse_args()
    kernels = [k for k in args.kernels.split(",") if k]
    for k in kernels:
        if k not in KERNELS:
            parser.error(f"unknown kernel {k!r}; expected one of {','.join(KERNELS)}")
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    results = []
    for name, ply, pcd, voxel in args.input:
        results += run_input(name, ply, pcd, float(voxel), args.threads, args.reps, kernels)
    doc = {"tool": "open3d", "version": o3d.__version__, "results": results}
    text = json.dumps(doc, indent=2)
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            f.write(text + "\n")
    else:
        print(text)


if __name__ == "__main__":
    main()
