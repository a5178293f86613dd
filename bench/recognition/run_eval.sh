#!/usr/bin/env bash
# Recognition benchmark on simulated bins: recognition rate (ADD / ADD-S < 10 % of the diameter) over
# visible instances, precision, time per scene per model, and the recognition-vs-occlusion plot.
# Usage: bench/recognition/run_eval.sh BUILD_DIR [SCENES] [TYPES] [PRESET] [METHOD: vp | ppf | grf | auto]
set -euo pipefail
build=${1:?usage: run_eval.sh BUILD_DIR [SCENES] [TYPES] [PRESET] [METHOD]}
scenes=${2:-10}
types=${3:-flange,l_bracket,hex_nut}
preset=${4:-small}
method=${5:-vp}
out=${OUT:-/tmp/rpk_recognition_eval.json}
png=${PNG:-${out%.json}_occlusion.png}
"$build/apps/rpk/rpk" recognize eval --method "$method" --scenes "$scenes" --types "$types" --preset "$preset" -o "$out"
/usr/bin/python3 "$(dirname "$0")/plot_occlusion.py" "$out" -o "$png" --label "$method (default verification)"
echo "summary written to $out, plot to $png"
