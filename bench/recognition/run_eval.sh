#!/usr/bin/env bash
# Recognition benchmark on simulated bins: recognition rate (ADD / ADD-S < 10 % of the diameter) over
# visible instances, precision, time per scene per model. Usage: bench/recognition/run_eval.sh BUILD_DIR [SCENES] [TYPES]
set -euo pipefail
build=${1:?usage: run_eval.sh BUILD_DIR [SCENES] [TYPES]}
scenes=${2:-10}
types=${3:-flange,l_bracket,hex_nut}
out=${OUT:-/tmp/rpk_recognition_eval.json}
"$build/apps/rpk/rpk" recognize eval --scenes "$scenes" --types "$types" -o "$out"
echo "summary written to $out"
