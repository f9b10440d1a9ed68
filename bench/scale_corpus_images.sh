#!/usr/bin/env bash
# The scale corpus from photos (issue #15): the rooms of bench/scale_corpus.sh (same kinds, seeds,
# sizes and surveyed heights, so the same geometry and the same walk), rendered as 40 photos of
# 800 x 600 and taken through the whole pipeline (`metricsfm run --accept-best`), the scale scored
# against the generator's camera poses (`metricsfm evaluate --reference-poses truth.json`). Each
# room's line sits beside the corpus's own rows for it (its scan with the true cameras, and the
# plain oracle), with the largest model's share of the photos and its camera centres' RMS against
# the generator's after a similarity (a wrong sparse model shows there, whatever the scale says),
# then the summary and calibration (bench/scale_corpus_summary.py, which also takes several runs'
# rows.txt together). About 2-3 minutes a room on 2 cores.
# Usage: bench/scale_corpus_images.sh [BUILD_DIR] [ROOMS_PER_KIND] [FIRST_SEED] [OUT]
set -euo pipefail
build=${1:-build}
per_kind=${2:-2}
first=${3:-1}
out=${4:-bench/out/scale_corpus_images}
bin="$build/metricsfm"
corpus="$build/bench/bench_scale_corpus"
for b in "$bin" "$corpus"; do
  [ -x "$b" ] || { echo "$b not built (cmake --build $build)" >&2; exit 6; }
done
mkdir -p "$out"
# The corpus's rows for the same rooms: the oracle and the scan with its cameras.
"$corpus" "$per_kind" "$first" 0.03 > "$out/corpus.txt"
kinds=(office meeting kitchen_diner living bedroom sparse cluttered nonstandard)
: > "$out/rows.txt"
for k in "${!kinds[@]}"; do
  kind=${kinds[$k]}
  for ((n = first; n < first + per_kind; ++n)); do
    seed=$(( (k + 1) * 1000 + n ))
    room="$out/${kind}_$seed"
    [ -f "$room/truth.json" ] || "$bin" synth --out "$room" --seed "$seed" --room-kind "$kind" --room-min 3 --room-max 7 \
      --heights surveyed -q > /dev/null
    start=$(date +%s)
    rc=0
    [ -f "$room/ws/metric/transform.json" ] ||
      "$bin" run --images "$room/images" --workspace "$room/ws" --accept-best -q > "$room/run.log" 2>&1 || rc=$?
    "$bin" evaluate --model "$room/ws/metric" --reference-poses "$room/truth.json" --out "$room/eval" -q \
      > "$room/eval.log" 2>&1 || true
    # The sparse model's cameras against the generator's (also for a refused scale).
    "$bin" evaluate --model "$room/ws/sparse/0" --reference-poses "$room/truth.json" --out "$room/eval_sparse" -q \
      > /dev/null 2>&1 || true
    seconds=$(( $(date +%s) - start ))
    line=$(grep -E "^$kind +$seed +scan\+cameras" "$out/corpus.txt" || true)
    python3 - "$room" "$kind" "$seed" "$rc" "$seconds" "$line" >> "$out/rows.txt" <<'EOF'
import json, os, re, sys
room, kind, seed, rc, seconds, line = sys.argv[1:]
status, err, post, cover = "refused", 0.0, 0.0, ""
try:
    t = json.load(open(os.path.join(room, "ws", "metric", "transform.json")))
    status = t.get("status", "refused")
    if status == "undetermined":
        status = "refused"
    if status != "refused":
        e = json.load(open(os.path.join(room, "eval", "eval.json")))["scale_error_pct"]
        truth = t["scale"] / (1 + e / 100)
        lo, hi = t["scale_interval95"]
        err, post = e, t.get("posterior", 1.0)
        cover = "in " if lo <= truth <= hi else "OUT"
        miss = 0 if cover == "in " else min(abs(lo / truth - 1), abs(hi / truth - 1)) * 100
        cover += " miss %.2f" % miss if miss else ""
except Exception as ex:
    status = "failed(%s)" % type(ex).__name__
m = re.search(r"(ok|ambiguous|refused)\s+err\s+([+-][0-9.]+) %.*oracle\s+([+-][0-9.]+) % (decides|cannot decide)", line)
scan = "%s %s %%" % (m.group(1), m.group(2)) if m else "?"
oracle = "%s %% %s" % (m.group(3), m.group(4)) if m else "?"
centres = "?"
try:  # the cameras against the generator's, after a similarity: a sparse model that is wrong shows here
    centres = "%.1f cm" % (100 * json.load(open(os.path.join(room, "eval_sparse", "eval.json")))["pose_rms_m"])
except Exception:
    pass
registered = "?"
try:  # the largest model's images of all the photos
    models = json.load(open(os.path.join(room, "ws", "sparse_models.json")))
    sizes = [len(m["images"]) for m in models["models"]]
    registered = "%d/%d in %d" % (sizes[0], sum(sizes) + len(models["unregistered"]), len(sizes))
except Exception:
    pass
print("%-13s %-5s images %-9s err %+7.2f %%  p %.2f  %-14s | scan+cameras %-18s | oracle %s | run rc %s %s s | registered %s models | centres %s" %
      (kind, seed, status, err, post, cover, scan, oracle, rc, seconds, registered, centres))
EOF
    tail -1 "$out/rows.txt"
  done
done
python3 "$(dirname "$0")/scale_corpus_summary.py" "$out/rows.txt"
