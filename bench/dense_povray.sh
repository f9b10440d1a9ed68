#!/usr/bin/env bash
# Dense stage on rooms from a second, independent renderer (issue #18): each seed's demo-preset
# room is generated (`metricsfm synth`), rendered again by POV-Ray (bench/povray_room.py: its own
# procedural textures and area light, the same geometry and cameras), and both renderings go
# through bench_dense (sparse model, our CPU dense stage, scored against the room's truth: points
# within 2 / 5 cm, surface seen by two cameras covered within 5 cm, time per image).
#   bench/dense_povray.sh [BUILD_DIR] [OUT_DIR] [SEEDS]   (default: build, /tmp/metricsfm-bench-povray, "7 11 12")
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build}
OUT=${2:-/tmp/metricsfm-bench-povray}
SEEDS=${3:-7 11 12}
BENCH=$BUILD/bench/bench_dense
[ -x "$BENCH" ] || { echo "dense_povray.sh: $BENCH not built (cmake --build $BUILD --target bench_dense)" >&2; exit 6; }
command -v povray >/dev/null || { echo "dense_povray.sh: povray is not installed (apt-get install povray)" >&2; exit 6; }
mkdir -p "$OUT"
echo "machine: $(nproc) cores, $(uname -m); $(date -u +%FT%TZ); load $(cut -d' ' -f1-3 /proc/loadavg)"
for s in $SEEDS; do
  d=$OUT/seed$s
  [ -f "$d/synth/truth.json" ] || "$BUILD/metricsfm" synth --out "$d/synth" --seed "$s" --preset demo --quiet
  [ -f "$d/povray/truth.json" ] || python3 "$ROOT/bench/povray_room.py" "$d/synth" "$d/povray" >"$d/povray.log"
  for r in synth povray; do
    "$BENCH" "$d/ws-$r" "$d/$r" demo "$s" | sed "s/^/seed $s $r: /"
  done
done
