#!/usr/bin/env bash
# A generated flat at several sizes: `metricsfm synth --preset flat` at each image count (the same
# flat: one seed, one room count), then bench/pairing.sh on its photos under shuffled names, one
# line per size and matcher (registered images, models, matching and mapping seconds, peak memory).
#   bench/flat_sizes.sh OUT [SEED] [PATH] [SIZES] [MATCHERS]
#   e.g. bench/flat_sizes.sh bench/out/flat 3 walk "40 100 200 400" "retrieval exhaustive"
# PATH is walk or collection; the flat is 4 rooms (--rooms 4), 800 x 600 photos.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=$1
SEED=${2:-3}
PATH_KIND=${3:-walk}
SIZES=${4:-"40 100 200 400"}
MATCHERS=${5:-retrieval}
mkdir -p "$OUT"
for n in $SIZES; do
  scene=$OUT/flat_${PATH_KIND}_$n
  [ -f "$scene/truth.json" ] || build/metricsfm synth --out "$scene" --seed "$SEED" --preset flat --rooms 4 \
    --path "$PATH_KIND" --images "$n" -q >/dev/null
  # shellcheck disable=SC2086
  bench/pairing.sh "$scene/images" "$OUT/pairing_${PATH_KIND}_$n" $MATCHERS | sed "s/^/$PATH_KIND $n  /"
done
