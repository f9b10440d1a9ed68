#!/usr/bin/env bash
# Time of `metricsfm synth` for 40 frames of 800 x 600 (the default preset), RUNS times (default 3);
# prints each run and the median wall time. Target: under 60 s on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${RUNS:-3}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
times=()
for i in $(seq "$RUNS"); do
  start=$(date +%s.%N)
  build/metricsfm synth --out "$OUT/run$i" --seed "$i" --images 40 --width 800 --height 600 -q >/dev/null
  end=$(date +%s.%N)
  t=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.2f", b - a }')
  times+=("$t")
  echo "run $i: ${t} s"
done
median=$(printf '%s\n' "${times[@]}" | sort -n | sed -n "$(( (RUNS + 1) / 2 ))p")
echo "synth 40 x 800x600 on $(nproc) cores: median ${median} s over $RUNS runs"
