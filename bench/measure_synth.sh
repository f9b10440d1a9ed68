#!/usr/bin/env bash
# Room measurements on generated rooms (docs/measure.md records the figures): `synth --preset demo`
# for seeds FIRST..FIRST+ROOMS-1 (rooms of varied size), `metricsfm run` (which ends with measure),
# then width, length, ceiling height and floor area from WS/metric/room.json against truth.json:
# the error of each, the median and p90 over the rooms, and how often the 95 % interval covers the
# truth. A run refused for its scale (exit 5) is counted as a refusal, not scored.
# Each room is measured twice: from its photos (the walk, `run`) and from its camera-less laser
# scan (`scale --cloud scene/scan.ply`, then `measure`): the walks never see the ceiling, the scan
# does, so the ceiling's height is scored on the scans.
# SHAPE l makes every room an L (`synth --room-shape l`: a full-height block in one corner), SHAPE
# chamfer cuts one corner off with a wall across it (`--room-shape chamfer`); the outline is scored
# too: its number of sides against the truth's, and each side's length (both sorted) against the
# true side's.
# Usage: bench/measure_synth.sh [ROOMS=10] [FIRST=1] [OUT=bench/out/measure] [SHAPE=rectangle]
set -euo pipefail
cd "$(dirname "$0")/.."
rooms=${1:-10}
first=${2:-1}
out=${3:-bench/out/measure}
shape=${4:-rectangle}
bin=${METRICSFM_BIN:-build/metricsfm}  # another build: METRICSFM_BIN=path
[ -x "$bin" ] || { echo "$bin is not built (tools/setup.sh)" >&2; exit 6; }
mkdir -p "$out"
for ((s = first; s < first + rooms; s++)); do
  d="$out/seed$s"
  [ -f "$d/scene/truth.json" ] || "$bin" synth --out "$d/scene" --seed "$s" --preset demo --room-shape "$shape" --quiet
  set +e
  "$bin" run --images "$d/scene/images" --workspace "$d/ws" --quiet >"$d/run.log" 2>&1
  rc=$?
  # A resumed run keeps room.json; measuring again makes the figures this build's.
  [ $rc -ne 0 ] || "$bin" measure --workspace "$d/ws" --force --quiet >>"$d/run.log" 2>&1 || rc=$?
  echo $rc >"$d/rc"
  # The metric cameras against the true ones: which true axis each span runs along (and the scale's own error).
  [ $rc -ne 0 ] || "$bin" evaluate --model "$d/ws/metric" --reference-poses "$d/scene/truth.json" --out "$d/eval" \
    --quiet >>"$d/run.log" 2>&1
  "$bin" scale --cloud "$d/scene/scan.ply" --workspace "$d/ws_scan" --force --quiet >"$d/scan.log" 2>&1
  rc=$?
  [ $rc -ne 0 ] || "$bin" measure --workspace "$d/ws_scan" --force --quiet >>"$d/scan.log" 2>&1 || rc=$?
  echo $rc >"$d/rc_scan"
  set -e
done
python3 - "$out" "$first" "$rooms" <<'PY'
import json, math, os, re, statistics, sys
out, first, rooms = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
def p90(v):
    v = sorted(v)
    return v[min(len(v) - 1, math.ceil(0.9 * len(v)) - 1)]
def span_axis(room, key, rotation):
    """The true axis (0: x, the room's width; 1: y, its depth) the span `key` runs across, from its walls' normals."""
    m = re.search(r"segments (\d+) and (\d+)", room[key]["basis"])
    if not m:
        return None
    wall = next((w for w in room["walls"] if w["segment"] == int(m.group(1))), None)
    if wall is None:
        return None
    n = [sum(rotation[i][j] * (wall["normal"] + [0.0])[j] for j in range(3)) for i in range(2)]
    return 0 if abs(n[0]) > abs(n[1]) else 1
def span_truths(room, t, eval_path):
    """The true extent along each span's own axis. Sorting the truth's two sides against the measured ones would
    pair a measured span with the other side of a near-square room whenever one side is only a lower bound."""
    if not eval_path or not os.path.exists(eval_path):
        return {}
    sim = json.load(open(eval_path))["similarity_model_to_reference"]
    scale = math.sqrt(sum(sim[i][0] ** 2 for i in range(3)))
    rotation = [[sim[i][j] / scale for j in range(3)] for i in range(3)]
    axes = {k: span_axis(room, k, rotation) for k in ("width", "length")}
    if axes["width"] is None and axes["length"] is not None:
        axes["width"] = 1 - axes["length"]
    if axes["length"] is None and axes["width"] is not None:
        axes["length"] = 1 - axes["width"]
    if None in axes.values() or axes["width"] == axes["length"]:
        return {}
    sides = (t["width"], t["depth"])
    return {k: sides[a] for k, a in axes.items()}
def outline_sides(room, t):
    """Sides of the measured outline against the true one's: (true count, measured count, |error| % of each side,
    both sorted by length, when the counts agree and every side has its wall)."""
    if "outline" not in t or not room.get("outline"):
        return None
    def lengths(poly):
        return sorted(math.dist(poly[k], poly[(k + 1) % len(poly)]) for k in range(len(poly)))
    true, meas = lengths(t["outline"]), lengths(room["outline"])
    if len(true) != len(meas) or not room.get("outline_complete"):
        return len(true), len(meas), []
    return len(true), len(meas), [abs(100 * (m / s - 1)) for m, s in zip(meas, true)]
def score(variant, ws_name, rc_name):
    errs = {k: [] for k in ("width", "length", "ceiling_height", "floor_area")}
    covered = total = refused = bounds = bounds_held = outlines = outlines_right = 0
    side_err_all = []
    print(f"## {variant}")
    print(f"{'seed':>4} {'rc':>3} {'width':>16} {'length':>16} {'ceiling':>16} {'area':>16} {'outline':>16}")
    for s in range(first, first + rooms):
        d = os.path.join(out, f"seed{s}")
        rc = int(open(os.path.join(d, rc_name)).read())
        t = json.load(open(os.path.join(d, "scene", "truth.json")))["room"]
        truth = {"width": min(t["width"], t["depth"]), "length": max(t["width"], t["depth"]), "ceiling_height": t["ceiling"]}
        truth["floor_area"] = t.get("floor_area", truth["width"] * truth["length"])
        if rc != 0:
            refused += 1
            print(f"{s:>4} {rc:>3} (refused)")
            continue
        room = json.load(open(os.path.join(d, ws_name, "metric", "room.json")))
        truth.update(span_truths(room, t, os.path.join(d, "eval", "eval.json") if ws_name == "ws" else None))
        cells = []
        for k in errs:
            f = room[k]
            if f["value"] is None:
                cells.append("unknown")
                continue
            e = 100 * (f["value"] / truth[k] - 1)
            if f["hi95"] is None:  # a lower bound ("at least"): scored apart, it must not exceed the truth
                bounds += 1
                bounds_held += f["lo95"] <= truth[k]
                cells.append(f">={f['value']:.3f}")
                continue
            errs[k].append(abs(e))
            total += 1
            covered += f["lo95"] <= truth[k] <= f["hi95"]
            cells.append(f"{f['value']:.3f} ({e:+.2f}%)")
        sides = outline_sides(room, t)
        if sides:
            n_true, n_meas, side_errs = sides
            outlines += 1
            outlines_right += n_true == n_meas
            if side_errs:
                side_err_all.extend(side_errs)
            cells.append(f"{n_meas}/{n_true} sides" + (f" {statistics.median(side_errs):.2f}%" if side_errs else ""))
        print(f"{s:>4} {rc:>3} " + " ".join(f"{c:>16}" for c in cells))
    for k, v in errs.items():
        if v:
            print(f"{k}: {len(v)} rooms measured, |error| median {statistics.median(v):.2f} %, p90 {p90(v):.2f} %, max {max(v):.2f} %")
    print(f"95 % intervals covering the truth: {covered} of {total}" + (f" ({100 * covered / total:.0f} %)" if total else ""))
    print(f"lower bounds (a side not seen): {bounds}, holding (lo95 <= truth): {bounds_held}")
    print(f"refused: {refused} of {rooms}")
    if outlines:
        print(f"outlines with the true number of sides: {outlines_right} of {outlines}"
              + (f"; their sides' |error| median {statistics.median(side_err_all):.2f} %, p90 {p90(side_err_all):.2f} %"
                 if side_err_all else ""))
score("photos (the walk, run)", "ws", "rc")
score("camera-less scan (scale --cloud scene/scan.ply, measure)", "ws_scan", "rc_scan")
PY
python3 "$(dirname "$0")/doors_score.py" "$out" "$first" "$rooms"
