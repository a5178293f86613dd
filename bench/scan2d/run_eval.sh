#!/bin/sh
# Full-log evaluation of rpk scan2d on the Freiburg benchmark logs (intel, aces, fr079): the paper's
# sweeps (Tables 1-6 structure) as JSON, one TUM trajectory per method for the plots, then the same
# method table with ICP against a local map. Usage: bench/scan2d/run_eval.sh BUILD_DIR OUT_DIR
set -eu
BUILD=${1:-build}
OUT=${2:-/tmp/rpk_scan2d_eval}
DATA=${RPK_SHARED_DATA:-$(dirname "$0")/../../../shared/data}/freiburg_slam_benchmark_2d
RPK=$BUILD/apps/rpk/rpk
mkdir -p "$OUT"
for log in aces fr079 intel; do
  "$RPK" scan2d sweep "$DATA/$log.clf.gz" "$DATA/$log.relations" --json -q > "$OUT/sweep_$log.json"
done
for log in aces fr079 intel; do
  for m in odometry icp directional directional+icp directional+plicp; do
    "$RPK" scan2d odometry "$DATA/$log.clf.gz" --method "$m" -o "$OUT/traj_${log}_$m.txt" -q
  done
done
for log in aces fr079 intel; do
  for m in icp directional+icp directional+plicp; do
    "$RPK" scan2d odometry "$DATA/$log.clf.gz" --method "$m" --local-map -o "$OUT/traj_${log}_${m}_localmap.txt" -q
    "$RPK" scan2d eval "$OUT/traj_${log}_${m}_localmap.txt" "$DATA/$log.relations" --json > "$OUT/eval_${log}_${m}_localmap.json"
  done
done
echo "done: $OUT"
