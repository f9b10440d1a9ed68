#!/usr/bin/env bash
# Pair selection at size: `metricsfm reconstruct --sparse-only` on one photo folder under names in
# no capture order, once per matcher, in the same run; one line per matcher with its pairs,
# verified pairs, registered images, models, matching and mapping seconds and peak memory (from
# WS/report.json), and the CPU seconds of the whole command with COLMAP's (user + system, from
# /usr/bin/time: less disturbed than wall time when the machine is shared).
#   bench/pairing.sh IMAGE_DIR OUT [MATCHER...]   (default: retrieval sequential exhaustive)
# MATCHER is a --matcher value, or colmap-retrieval / colmap-exhaustive for COLMAP's own matchers
# (--matching-backend colmap). The folder is copied under shuffled names (seeded, so that every
# matcher sees the same order).
set -euo pipefail
cd "$(dirname "$0")/.."
SRC=$1
OUT=$2
shift 2
MATCHERS=("$@")
[ ${#MATCHERS[@]} -gt 0 ] || MATCHERS=(retrieval sequential exhaustive)
rm -rf "$OUT"
mkdir -p "$OUT/shuffled"
ls "$SRC" | grep -iE '\.(jpe?g|png)$' | sort | /usr/bin/python3 -c '
import random, sys
names = [l.strip() for l in sys.stdin]
random.Random(7).shuffle(names)
for i, n in enumerate(names): print(n, "p%05d.%s" % (i, n.rsplit(".", 1)[1]))
' | while read -r from to; do ln -s "$(realpath "$SRC/$from")" "$OUT/shuffled/$to"; done
n=$(ls "$OUT/shuffled" | wc -l)
for m in "${MATCHERS[@]}"; do
  ws=$OUT/ws_$m
  backend=ours
  matcher=$m
  case $m in colmap-*) backend=colmap; matcher=${m#colmap-} ;; esac
  start=$(date +%s.%N)
  rc=0
  /usr/bin/time -f "%U %S" -o "$OUT/$m.cpu" build/metricsfm reconstruct --images "$OUT/shuffled" --workspace "$ws" \
    --sparse-only --matcher "$matcher" --matching-backend "$backend" -q >"$OUT/$m.log" 2>&1 || rc=$?
  end=$(date +%s.%N)
  /usr/bin/python3 - "$ws/report.json" "$m" "$n" "$rc" "$start" "$end" "$OUT/$m.cpu" <<'EOF'
import json, sys
path, m, n, rc, t0, t1, cpu_file = sys.argv[1:]
try:
    cpu = sum(float(x) for x in open(cpu_file).read().split()[-2:])
except Exception:
    cpu = 0
try:
    st = json.load(open(path))["stages"]
except Exception:
    st = {}
ma, mp = st.get("matching", {}), st.get("mapping", {})
peak = max([s.get("peak_memory_mb", 0) for s in st.values() if isinstance(s, dict)] or [0])
print("%-18s images %4s  pairs %6d  verified %6d  registered %4d  models %2d  matching %7.1f s  mapping %7.1f s  "
      "total %7.1f s  cpu %7.1f s  peak %6.0f MB  rc %s" % (m, n, ma.get("pairs", 0), ma.get("verified_pairs", 0),
      mp.get("registered", 0), mp.get("models", 0), ma.get("seconds", 0), mp.get("seconds", 0),
      float(t1) - float(t0), cpu, peak, rc))
EOF
done
