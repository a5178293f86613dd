#!/bin/sh
# Full-log evaluation of rpk scan2d on the Freiburg benchmark logs (intel, aces, fr079): the paper's
# sweeps (Tables 1-6 structure) as JSON, one TUM trajectory per method, the same method table with ICP
# against a local map, ATE against the SLAM-corrected Radish logs of the same recordings, the PCL ICP peer
# (when built: RPK_WITH_PEERS=ON), the trajectory plots and the markdown tables (OUT_DIR/tables.md).
# Usage: bench/scan2d/run_eval.sh BUILD_DIR OUT_DIR [PLOT_DIR]
set -eu
HERE=$(dirname "$0")
BUILD=${1:-build}
OUT=${2:-/tmp/rpk_scan2d_eval}
PLOTS=${3:-}
SHARED=${RPK_SHARED_DATA:-$HERE/../../../shared/data}
DATA=$SHARED/freiburg_slam_benchmark_2d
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
# ATE: the Radish corrected logs are the same recordings (radish_reference.py matches the scans verbatim).
for pair in intel:intel aces:aces fr079:freiburg-079; do
  log=${pair%%:*}
  /usr/bin/python3 "$HERE/radish_reference.py" "$DATA/$log.clf.gz" "$SHARED/radish_corrected_2d_logs/${pair#*:}-corrected.log.gz" \
    "$OUT/ref_$log.tum"
  for m in odometry icp directional directional+icp directional+plicp; do
    "$RPK" eval ate "$OUT/ref_$log.tum" "$OUT/traj_${log}_$m.txt" --max-dt 0.001 --json -o "$OUT/aligned_${log}_$m.txt" \
      > "$OUT/ate_${log}_$m.json"
  done
done
PEER=$BUILD/bench/scan2d/bench_scan2d_pcl_icp
if [ -x "$PEER" ]; then OMP_NUM_THREADS=1 "$PEER" --data "$DATA" --pairs 300 --json "$OUT/pcl_icp_peer.json"; fi
if [ -n "$PLOTS" ]; then /usr/bin/python3 "$HERE/plot_trajectories.py" "$OUT" "$SHARED" "$PLOTS"; fi
/usr/bin/python3 "$HERE/make_tables.py" "$OUT" > "$OUT/tables.md"
echo "done: $OUT"
