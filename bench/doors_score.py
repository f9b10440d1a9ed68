#!/usr/bin/env python3
"""Doors found by `measure` against the generator's truth, over the rooms of bench/measure_synth.sh.

A truth door is its leaf and frame (the leaf's width plus 7 cm each side: what stands off the
wall). It is matched to a door found in the wall of the same length (within 0.3 m) whose centre
lies as far from one end of that wall (within 0.3 m): the metric frame is the model's, not the
truth's, so doors are compared by where they stand along their walls. Prints one line per room,
then recall, precision, the width errors of the matched doors and how often their 95 % intervals
hold the truth. Usage: bench/doors_score.py OUT FIRST ROOMS
"""
import json
import math
import os
import statistics
import sys

FRAME = 0.07  # the generator's door frame, each side (src/synth/layout.cpp)


def truth_doors(truth):
    w, d = truth["room"]["width"], truth["room"]["depth"]
    out = []
    for o in truth["objects"]:
        if o["class"] != "door":
            continue
        x, y = o["position"][0], o["position"][1]
        on_x_wall = min(abs(y), abs(y - d)) < min(abs(x), abs(x - w))
        length, along = (w, x) if on_x_wall else (d, y)
        out.append({"width": 2 * o["parts"][0]["half_size"][0] + 2 * FRAME, "length": length, "along": along})
    return out


def found_doors(room):
    walls = {w["segment"]: w for w in room["walls"]}
    out = []
    for door in room.get("doors", []):
        w = walls.get(door["wall_segment"])
        if w is None:
            continue
        n = w["normal"]
        corners = [c for c in room["outline"] if abs(n[0] * c[0] + n[1] * c[1] - w["offset"]) < 1e-3]
        if len(corners) != 2:
            continue
        u = (-n[1], n[0])
        a = [abs((door["centre"][0] - c[0]) * u[0] + (door["centre"][1] - c[1]) * u[1]) for c in corners]
        length = math.dist(corners[0], corners[1])
        out.append({"width": door["width"], "length": length, "along": a})
    return out


def main():
    out, first, rooms = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    n_truth = n_found = matched = covered = 0
    errors = []
    for s in range(first, first + rooms):
        d = os.path.join(out, f"seed{s}")
        room_file = os.path.join(d, "ws", "metric", "room.json")
        if not os.path.exists(room_file):
            continue
        truth = truth_doors(json.load(open(os.path.join(d, "scene", "truth.json"))))
        found = found_doors(json.load(open(room_file)))
        n_truth += len(truth)
        n_found += len(found)
        cells = []
        used = set()
        for t in truth:
            hit = None
            for i, f in enumerate(found):
                if i not in used and abs(f["length"] - t["length"]) < 0.3 and min(abs(a - t["along"]) for a in f["along"]) < 0.3:
                    hit = i
                    break
            if hit is None:
                cells.append(f"{t['width']:.2f} missed")
                continue
            used.add(hit)
            fw = found[hit]["width"]
            matched += 1
            errors.append(abs(fw["value"] - t["width"]))
            ok = fw["lo95"] <= t["width"] <= fw["hi95"]
            covered += ok
            cells.append(f"{t['width']:.2f} -> {fw['value']:.2f} [{fw['lo95']:.2f}, {fw['hi95']:.2f}]{'' if ok else ' MISS'}")
        extra = len(found) - len(used)
        print(f"seed {s}: " + "; ".join(cells) + (f"; {extra} found that no truth door explains" if extra else ""))
    print(f"doors: {n_truth} in the rooms, {n_found} found, {matched} matched (recall {100 * matched / max(1, n_truth):.0f} %, "
          f"precision {100 * matched / max(1, n_found):.0f} %)")
    if errors:
        print(f"matched widths: |error| median {100 * statistics.median(errors):.1f} cm, max {100 * max(errors):.1f} cm; "
              f"95 % intervals holding the truth: {covered} of {matched}")


if __name__ == "__main__":
    main()
