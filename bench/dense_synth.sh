#!/usr/bin/env bash
# Dense stage (our CPU PatchMatch + COLMAP's stereo_fusion) on generated rooms: accuracy and
# completeness against the room's truth, time per image, peak memory (/usr/bin/time -v).
#   bench/dense_synth.sh [BUILD_DIR] [OUT_DIR] [CASES]
# CASES (default "demo default"): demo = 30 images 640x480, default = 40 images 800x600,
# large = 100 images 800x600 (memory target). Each case: the room is generated and reconstructed
# (sparse) once, then the dense stage runs forced; the figures line comes from bench_dense.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
OUT=${2:-/tmp/metricsfm-bench-dense}
CASES=${3:-demo default}
BENCH=$BUILD/bench/bench_dense
[ -x "$BENCH" ] || { echo "dense_synth.sh: $BENCH not built (cmake --build $BUILD --target bench_dense)" >&2; exit 6; }
mkdir -p "$OUT"
echo "machine: $(nproc) cores, $(uname -m); $(date -u +%FT%TZ); load $(cut -d' ' -f1-3 /proc/loadavg)"
for c in $CASES; do
  case $c in
    demo) args=(demo 7) ;;
    default) args=(default 7) ;;
    large) args=(default 8 images=100) ;;
    *) echo "unknown case $c" >&2; exit 2 ;;
  esac
  log=$OUT/$c.time
  /usr/bin/time -v "$BENCH" "$OUT/$c-ws" "$OUT/$c" "${args[@]}" 2> "$log" | sed "s/^/$c: /"
  grep -E "Maximum resident|Elapsed \(wall|User time|System time" "$log" | sed "s/^\s*/$c: /"
done
