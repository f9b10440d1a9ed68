#!/usr/bin/env bash
# A generated flat's walk-through video end to end (issue #18): `metricsfm synth --preset video`
# through a flat of ROOMS rooms, SECONDS at 30 fps of 640 x 480 (the preset's motion blur), then
# `metricsfm run --video` from an empty workspace, then `metricsfm evaluate` against the scan and the
# generator's poses. One line: keyframes, registered, models, camera centres' RMS after a similarity
# (metres and as a share of the walk's length), scale error, the whole run's wall time, each stage's
# seconds and the peak memory (report.json). Rendering 10 minutes takes about an hour on 2 cores.
#   bench/video_flat.sh OUT [SECONDS] [SEED] [ROOMS] [-- extra run flags]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=$1
SECONDS_OF_VIDEO=${2:-600}
SEED=${3:-3}
ROOMS=${4:-4}
shift $(( $# < 4 ? $# : 4 ))
[ "${1:-}" = "--" ] && shift
scene=$OUT/scene
ws=$OUT/ws
mkdir -p "$OUT"
[ -f "$scene/video.mp4" ] || build/metricsfm synth --out "$scene" --seed "$SEED" --preset video --rooms "$ROOMS" \
  --images $(( SECONDS_OF_VIDEO * 30 )) --width 640 --height 480 -q > /dev/null
rm -rf "$ws"
start=$(date +%s.%N)
rc=0
/usr/bin/time -f "%M" -o "$OUT/run.maxrss" build/metricsfm run --video "$scene/video.mp4" --workspace "$ws" "$@" -q \
  > "$OUT/run.log" 2>&1 || rc=$?
end=$(date +%s.%N)
build/metricsfm evaluate --workspace "$ws" --reference "$scene/scan.ply" --reference-poses "$scene/truth.json" \
  --out "$OUT/eval" -q > "$OUT/eval.log" 2>&1 || true
/usr/bin/python3 - "$scene/truth.json" "$ws" "$OUT" "$rc" "$start" "$end" <<'EOF'
import json, math, os, sys
truth, ws, out, rc, t0, t1 = sys.argv[1:]
frames = json.load(open(truth))["images"]
c = [f["camera_to_world"]["translation"] for f in frames]
path = sum(math.dist(c[i], c[i + 1]) for i in range(len(c) - 1))
def load(p):
    try: return json.load(open(p))
    except Exception: return {}
rep, ev, models = load(os.path.join(ws, "report.json")), load(os.path.join(out, "eval", "eval.json")), load(os.path.join(ws, "sparse_models.json"))
st = rep.get("stages", {})
frames_dir = os.path.join(ws, "frames")
keyframes = len(os.listdir(frames_dir)) if os.path.isdir(frames_dir) else 0
rms = ev.get("pose_rms_m") or float("nan")
peak = max([s.get("peak_memory_mb", 0) for s in st.values() if isinstance(s, dict)] or [0])
print("video %.0f s, %d frames, walk %.1f m | keyframes %d | registered %s | models %d | centres RMS %.3f m (%.3f %% of the walk) | "
      "scale error %+.2f %% (status %s) | run %.0f s rc %s | peak %.0f MB (process %.0f MB)" % (
      frames[-1]["timestamp"], len(frames), path, keyframes, st.get("mapping", {}).get("registered", "?"), len(models.get("models", [])),
      rms, 100 * rms / path, ev.get("scale_error_pct") or float("nan"), ev.get("metric_transform", {}).get("status", "?"),
      float(t1) - float(t0), rc, peak, float(open(os.path.join(out, "run.maxrss")).read().split()[-1]) / 1024))
print("stages: " + ", ".join("%s %.1f s" % (k, v.get("seconds", 0)) for k, v in st.items() if isinstance(v, dict)))
EOF
