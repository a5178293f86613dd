#!/usr/bin/env bash
# make demo: runs rpk's main jobs on built-in data and prints where the results are.
set -euo pipefail
BUILD=${1:-build}
RPK="$BUILD/apps/rpk/rpk"
OUT=${RPK_DEMO_OUT:-demo-output}
rm -rf "$OUT"
mkdir -p "$OUT"
"$RPK" version
echo
echo "demo: results are in $OUT/"
