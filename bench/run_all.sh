#!/usr/bin/env bash
# Runs every rpk benchmark and rewrites bench/BENCHMARK.md (called by `make bench`).
#   bash bench/run_all.sh BUILD_DIR
# Foundation: generates the inputs into bench/out/ with rpk's writers, then runs rpk (Google Benchmark),
# Open3D (/usr/bin/python3 bench/peers/open3d_foundation.py) and PCL (rpk_peer_pcl_foundation) on the
# same files at 1 and 2 threads, interleaved, RPK_BENCH_ROUNDS times; bench/make_tables.py merges the JSON.
# Then each bench/<area>/run.sh that exists is called with BUILD_DIR.
# Environment: RPK_BENCH_REPS (timed runs per kernel, default 3), RPK_BENCH_ROUNDS (default 2),
# RPK_BENCH_POINTS (generated cloud size, default 1000000), RPK_BENCH_THREADS (default "1 2"),
# RPK_BENCH_KERNELS (comma-separated subset of read_ply,read_pcd,kdtree_build,knn30,voxel,normals; default all),
# RPK_SHARED_DATA (default ../shared/data next to the repository), RPK_BENCH_ONLY_FOUNDATION=1 (skip the other areas).
# One-thread runs of every tool are pinned to CPU 0 with taskset: Open3D's tensor k-NN uses TBB, which only
# OMP_NUM_THREADS cannot limit; pinning every tool the same way keeps the comparison fair.
set -euo pipefail

if [[ $# -lt 1 ]]; then
  echo "usage: bash bench/run_all.sh BUILD_DIR" >&2
  exit 2
fi
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$(cd "$1" && pwd)"
OUT="$ROOT/bench/out"
REPS="${RPK_BENCH_REPS:-3}"
ROUNDS="${RPK_BENCH_ROUNDS:-2}"
POINTS="${RPK_BENCH_POINTS:-1000000}"
THREADS="${RPK_BENCH_THREADS:-1 2}"
SHARED="${RPK_SHARED_DATA:-$ROOT/../shared/data}"
KERNEL_ARGS=()
if [[ -n "${RPK_BENCH_KERNELS:-}" ]]; then KERNEL_ARGS=(--kernels "$RPK_BENCH_KERNELS"); fi
# The largest real scan in the shared data (271,575 finite points of a 640x480 Kinect frame).
REAL_SCAN="$SHARED/pcl_test_data/grabber_sequences_pcd/frame_20121214T142255.814212.pcd"
PYTHON=/usr/bin/python3

RPK_BENCH="$BUILD/bench/rpk_bench_foundation"
MAKE_INPUTS="$BUILD/bench/rpk_bench_make_inputs"
PCL_PEER="$BUILD/bench/rpk_peer_pcl_foundation"
for exe in "$RPK_BENCH" "$MAKE_INPUTS"; do
  if [[ ! -x "$exe" ]]; then
    echo "run_all.sh: $exe not found; configure with -DRPK_BUILD_BENCH=ON and build first" >&2
    exit 1
  fi
done

mkdir -p "$OUT"
rm -f "$OUT"/foundation_*.json

echo "== foundation: inputs" >&2
# input name, file stem, voxel size [m], description
INPUT_ARGS=()
INPUTS_META="$OUT/foundation_inputs.json"
gen_info=$("$MAKE_INPUTS" generate "$POINTS" "$OUT/generated")
INPUT_ARGS+=(--input generated "$OUT/generated.ply" "$OUT/generated.pcd" 0.05)
meta="{\"generated\": {\"info\": $gen_info, \"voxel\": 0.05, \"source\": \"synthetic room (bench/foundation/make_inputs.cpp, seed 20261213)\"}"
if [[ -f "$REAL_SCAN" ]]; then
  real_info=$("$MAKE_INPUTS" convert "$REAL_SCAN" "$OUT/kinect")
  INPUT_ARGS+=(--input kinect "$OUT/kinect.ply" "$OUT/kinect.pcd" 0.01)
  meta="$meta, \"kinect\": {\"info\": $real_info, \"voxel\": 0.01, \"source\": \"${REAL_SCAN#"$SHARED"/} (finite points)\"}"
else
  echo "run_all.sh: real scan $REAL_SCAN not found; only the generated cloud is measured" >&2
fi
echo "$meta}" > "$INPUTS_META"

pin() {  # pin THREADS CMD...: one-thread runs go to CPU 0
  local t="$1"; shift
  if [[ "$t" == 1 ]] && command -v taskset > /dev/null; then taskset -c 0 "$@"; else "$@"; fi
}

HAVE_OPEN3D=1
if ! "$PYTHON" -c "import open3d" > /dev/null 2>&1; then
  echo "run_all.sh: $PYTHON cannot import open3d (apt-get install python3-open3d); Open3D column left empty" >&2
  HAVE_OPEN3D=0
fi

for round in $(seq 1 "$ROUNDS"); do
  for t in $THREADS; do
    echo "== foundation: round $round/$ROUNDS, $t thread(s): rpk" >&2
    pin "$t" "$RPK_BENCH" "${INPUT_ARGS[@]}" "${KERNEL_ARGS[@]}" --threads "$t" --reps "$REPS" \
      --benchmark_out="$OUT/foundation_rpk_t${t}_r${round}.json" --benchmark_out_format=json > /dev/null
    if [[ "$HAVE_OPEN3D" == 1 ]]; then
      echo "== foundation: round $round/$ROUNDS, $t thread(s): Open3D" >&2
      OMP_NUM_THREADS="$t" pin "$t" "$PYTHON" "$ROOT/bench/peers/open3d_foundation.py" "${INPUT_ARGS[@]}" "${KERNEL_ARGS[@]}" \
        --threads "$t" --reps "$REPS" --out "$OUT/foundation_open3d_t${t}_r${round}.json"
    fi
    if [[ -x "$PCL_PEER" ]]; then
      echo "== foundation: round $round/$ROUNDS, $t thread(s): PCL" >&2
      OMP_NUM_THREADS="$t" pin "$t" "$PCL_PEER" "${INPUT_ARGS[@]}" "${KERNEL_ARGS[@]}" --threads "$t" --reps "$REPS" \
        --out "$OUT/foundation_pcl_t${t}_r${round}.json"
    else
      echo "run_all.sh: $PCL_PEER not built (RPK_WITH_PEERS=OFF); PCL column left empty" >&2
    fi
  done
done

"$PYTHON" "$ROOT/bench/make_tables.py" --results "$OUT" --markdown "$ROOT/bench/BENCHMARK.md" --repo "$ROOT"

# Other areas: bench/<area>/run.sh BUILD_DIR (each rewrites its own section of BENCHMARK.md).
if [[ "${RPK_BENCH_ONLY_FOUNDATION:-0}" == 1 ]]; then exit 0; fi
status=0
for script in "$ROOT"/bench/*/run.sh; do
  [[ -f "$script" ]] || continue
  echo "== $(basename "$(dirname "$script")")" >&2
  if ! bash "$script" "$BUILD"; then
    echo "run_all.sh: $script failed" >&2
    status=1
  fi
done
exit $status
