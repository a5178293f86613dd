#!/bin/sh
# rpk vs Open3D registration on the same pairs (Stanford bunny scans with bun.conf ground truth):
#   bench/registration/run.sh [BUILD_DIR] [THREADS]
# BUILD_DIR must be configured with -DRPK_BUILD_BENCH=ON and have bench_registration_pairs built.
# Inputs and raw JSON lines go to $RPK_BENCH_OUT (default /tmp/rpk_registration_bench).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
threads=${2:-2}
out=${RPK_BENCH_OUT:-/tmp/rpk_registration_bench}
export RPK_SHARED_DATA=${RPK_SHARED_DATA:-$here/../../../shared/data}
/usr/bin/python3 "$here/open3d_registration.py" prepare "$out"
"$build/bench/registration/bench_registration_pairs" "$out/pairs.json" "$out/rpk.jsonl" "$threads"
OMP_NUM_THREADS=$threads /usr/bin/python3 "$here/open3d_registration.py" run "$out/pairs.json" "$out/open3d.jsonl"
/usr/bin/python3 "$here/summarize.py" "$out/rpk.jsonl" "$out/open3d.jsonl" "$out/pairs.json"
