#!/bin/sh
# rpk vector pairs and rpk PPF against OpenCV surface_matching PPF (+ ICP) and PCL PPFRegistration, same
# scenes, same models, one run (Stanford bunny scans, rpk simulated bins, PCL milk carton):
#   bench/recognition/run_peers.sh [BUILD_DIR] [BINS] [THREADS] [METHODS] [DATASETS]
# BUILD_DIR must be configured with -DRPK_BUILD_BENCH=ON -DRPK_WITH_PEERS=ON and have
# bench_recognition_peers built. Raw JSON lines go to $RPK_BENCH_OUT/recognition_peers.jsonl
# (default /tmp/rpk_recognition_bench); the summary table is printed and saved next to them.
# RPK_BENCH_REPEAT (default 3) runs every method that many times per scene, interleaved, and reports the
# median time; RPK_VP_SETTINGS (key=value,...) overrides vector-pair settings for tuning.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-build}
bins=${2:-5}
threads=${3:-2}
methods=${4:-vp,ppf,opencv,pcl}
datasets=${5:-bunny,bins,milk}
out=${RPK_BENCH_OUT:-/tmp/rpk_recognition_bench}
mkdir -p "$out"
export RPK_SHARED_DATA=${RPK_SHARED_DATA:-$here/../../../shared/data}
export OMP_NUM_THREADS=$threads
"$build/bench/recognition/bench_recognition_peers" --datasets "$datasets" --methods "$methods" --bins "$bins" \
  --threads "$threads" --repeat "${RPK_BENCH_REPEAT:-3}" ${RPK_VP_SETTINGS:+--vp "$RPK_VP_SETTINGS"} --out "$out/recognition_peers.jsonl" 2> "$out/recognition_peers.log" | tee "$out/summary.md"
/usr/bin/python3 "$here/summarize_peers.py" "$out/recognition_peers.jsonl" | tee -a "$out/summary.md"
