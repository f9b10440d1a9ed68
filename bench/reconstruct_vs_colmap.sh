#!/usr/bin/env bash
# Sparse reconstruction, metricsfm against COLMAP on the same images in the same run:
#   (b) COLMAP as an expert runs it: feature_extractor (one camera) + exhaustive_matcher + mapper;
#   (a) COLMAP as a new user runs it: automatic_reconstructor --dense 0 --use_gpu 0 (with WITH_AUTO=1);
#   ours: metricsfm reconstruct (ingest + features + matching + mapping, from report.json).
# Usage: bench/reconstruct_vs_colmap.sh NAME IMAGE_DIR     (one line of figures per tool)
#        bench/reconstruct_vs_colmap.sh synth SEED         (generates a 40-image 800 x 600 room first)
set -euo pipefail
cd "$(dirname "$0")/.."
NAME=$1
SRC=$2
OUT=${BENCH_OUT:-bench/out/reconstruct}/$NAME
rm -rf "$OUT"
mkdir -p "$OUT"
if [ "$NAME" = synth ]; then
  build/metricsfm synth --out "$OUT/scene" --seed "$SRC" --images 40 --width 800 --height 600 -q >/dev/null
  SRC=$OUT/scene/images
fi
export QT_QPA_PLATFORM=offscreen
now() { date +%s.%N; }
dt() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }
count() {  # registered images and models in a COLMAP sparse folder
  local best=0 models=0
  for m in "$1"/*/; do
    [ -f "$m/images.bin" ] || continue
    models=$((models + 1))
    n=$(colmap model_analyzer --path "$m" 2>&1 | sed -n 's/.*Registered images: \([0-9]*\).*/\1/p')
    [ "${n:-0}" -gt "$best" ] && best=$n
  done
  echo "$best $models"
}
total=$(find "$SRC" -maxdepth 1 -type f \( -iname '*.jpg' -o -iname '*.png' -o -iname '*.jpeg' \) | wc -l)

# (b) expert COLMAP
B=$OUT/colmap_expert
mkdir -p "$B/sparse"
t0=$(now)
colmap feature_extractor --database_path "$B/db.db" --image_path "$SRC" --ImageReader.single_camera 1 \
  --SiftExtraction.use_gpu 0 >"$B/extract.log" 2>&1
t1=$(now)
colmap exhaustive_matcher --database_path "$B/db.db" --SiftMatching.use_gpu 0 >"$B/match.log" 2>&1
t2=$(now)
colmap mapper --database_path "$B/db.db" --image_path "$SRC" --output_path "$B/sparse" >"$B/map.log" 2>&1 || true
t3=$(now)
read -r breg bmod < <(count "$B/sparse")
b_total=$(dt "$t0" "$t3")
echo "$NAME colmap-expert: extract $(dt "$t0" "$t1") s, match $(dt "$t1" "$t2") s, map $(dt "$t2" "$t3") s, total $b_total s; registered $breg/$total in $bmod model(s)"

# (a) new-user COLMAP
if [ "${WITH_AUTO:-0}" = 1 ]; then
  A=$OUT/colmap_auto
  mkdir -p "$A"
  t0=$(now)
  colmap automatic_reconstructor --workspace_path "$A" --image_path "$SRC" --dense 0 --use_gpu 0 >"$A/auto.log" 2>&1 || true
  t1=$(now)
  read -r areg amod < <(count "$A/sparse")
  echo "$NAME colmap-auto: total $(dt "$t0" "$t1") s; registered $areg/$total in $amod model(s)"
fi

# ours
W=$OUT/metricsfm
t0=$(now)
build/metricsfm reconstruct --images "$SRC" --workspace "$W" -q >"$OUT/metricsfm.log" 2>&1 || true
t1=$(now)
read -r oreg omod < <(count "$W/sparse")
stages=$(awk 'BEGIN{RS="\"seconds\": "} NR>1 {split($0,a,","); s+=a[1]} END {printf "%.1f", s}' "$W/report.json")
echo "$NAME metricsfm: stages $stages s (wall $(dt "$t0" "$t1") s); registered $oreg/$total in $omod model(s); ratio to colmap-expert $(awk -v a="$stages" -v b="$b_total" 'BEGIN { printf "%.2f", a / b }')"
tr -d '\n ' < "$W/report.json" | grep -o '"[a-z]*":{[^}]*}' | sed "s/^/$NAME metricsfm stage /"
