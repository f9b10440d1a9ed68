#!/usr/bin/env python3
"""A generated room rendered by a second, independent renderer (issue #18): POV-Ray.

Reads a scene written by `metricsfm synth` (truth.json: the room's size, the camera, every image's pose, every
object's parts as boxes and vertical cylinders) and renders the same views with Debian's `povray`, with POV-Ray's own
procedural textures (wood, granite, bozo, crackle...) and an area light under the ceiling instead of our
rasteriser's look. Writes OUT/images/img_NNNN.png, OUT/truth.json (the same truth, image names .png, "renderer":
"povray") and OUT/scan.ply (the synth's scan of the same geometry), so that `metricsfm run --images OUT/images` can
be scored exactly as the synth's own rooms are.

The cameras are exact pinholes: POV-Ray's ray for screen position (x, y) in [-1/2, 1/2] is
direction + x right + y up, so direction = f z_c, right = W x_c, up = -H y_c (camera x right, y down, z forward).

Usage: bench/povray_room.py SYNTH_SCENE_DIR OUT_DIR [--quality 9] [--antialias 0.1]
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys

# Per class: a POV-Ray texture body. Everything textured as real surfaces are, walls nearly plain (painted).
TEXTURES = {
    "floor": "pigment { wood turbulence 0.06 color_map { [0 rgb <0.55,0.36,0.20>] [0.6 rgb <0.70,0.50,0.30>]"
             " [1 rgb <0.45,0.28,0.15>] } scale <0.04,0.04,1.5> rotate <0,90,0> }"
             " finish { diffuse 0.75 specular 0.15 roughness 0.05 }",
    "wall": "pigment { granite color_map { [0 rgb <0.86,0.84,0.80>] [1 rgb <0.78,0.76,0.72>] } scale 0.4 }"
            " finish { diffuse 0.8 }",
    "ceiling": "pigment { rgb <0.92,0.92,0.90> } finish { diffuse 0.8 }",
    "desk": "pigment { wood turbulence 0.1 color_map { [0 rgb <0.62,0.44,0.26>] [1 rgb <0.40,0.26,0.14>] }"
            " scale 0.03 rotate <90,0,0> } finish { diffuse 0.7 specular 0.2 }",
    "sofa": "pigment { bozo turbulence 0.5 color_map { [0 rgb <0.25,0.32,0.55>] [1 rgb <0.12,0.16,0.32>] }"
            " scale 0.015 } finish { diffuse 0.8 }",
    "chair": "pigment { crackle color_map { [0 rgb <0.15,0.15,0.15>] [1 rgb <0.55,0.12,0.10>] } scale 0.02 }"
             " finish { diffuse 0.8 }",
    "cabinet": "pigment { marble turbulence 0.8 color_map { [0 rgb <0.85,0.85,0.82>] [1 rgb <0.45,0.45,0.48>] }"
               " scale 0.2 } finish { diffuse 0.75 specular 0.1 }",
    "shelf": "pigment { wood turbulence 0.1 color_map { [0 rgb <0.75,0.62,0.42>] [1 rgb <0.55,0.42,0.25>] }"
             " scale 0.05 } finish { diffuse 0.75 }",
    "picture": "pigment { leopard turbulence 1.5 color_map { [0 rgb <0.9,0.7,0.1>] [0.5 rgb <0.1,0.3,0.6>]"
               " [1 rgb <0.8,0.1,0.2>] } scale 0.03 } finish { diffuse 0.8 }",
    "door": "pigment { wood turbulence 0.05 color_map { [0 rgb <0.78,0.70,0.58>] [1 rgb <0.66,0.56,0.44>] }"
            " scale 0.05 rotate <90,0,0> } finish { diffuse 0.75 specular 0.1 }",
    "window": "pigment { agate color_map { [0 rgb <0.70,0.82,0.95>] [1 rgb <0.35,0.55,0.30>] } scale 0.3 }"
              " finish { ambient 0.6 diffuse 0.3 }",
    "clutter": "pigment { agate color_map { [0 rgb <0.8,0.3,0.2>] [0.5 rgb <0.2,0.6,0.3>] [1 rgb <0.9,0.9,0.7>] }"
               " scale 0.05 } finish { diffuse 0.8 }",
}


TEXTURES["table"] = TEXTURES["desk"]


def texture_for(cls):
    for key in ("desk", "table", "sofa", "chair", "cabinet", "shelf", "picture", "door", "window"):
        if key in cls:
            return TEXTURES[key]
    if "bed" in cls:
        return TEXTURES["cabinet"]
    return TEXTURES["clutter"]


def vec(v):
    return "<%.6f,%.6f,%.6f>" % tuple(v)


def part_pov(part, texture):
    """A box or a vertical cylinder, local frame turned by yaw about z and moved to its centre, as a POV object."""
    c, h, yaw = part["center"], part["half_size"], part["yaw"]
    cy, sy = math.cos(yaw), math.sin(yaw)
    # POV's matrix maps (x, y, z) to (x m00 + y m10 + z m20 + m30, ...): rows are the images of the axes.
    m = "matrix <%.9f,%.9f,0, %.9f,%.9f,0, 0,0,1, %.6f,%.6f,%.6f>" % (cy, sy, -sy, cy, c[0], c[1], c[2])
    if part["shape"] == "cylinder":
        shape = "cylinder { <0,0,%.6f>, <0,0,%.6f>, 1 scale <%.6f,%.6f,1> }" % (-h[2], h[2], h[0], h[1])
    else:
        shape = "box { %s, %s }" % (vec([-h[0], -h[1], -h[2]]), vec(h))
    return "object { %s texture { %s } %s }\n" % (shape, texture, m)


def scene_pov(truth):
    room = truth["room"]
    w, d, c = room["width"], room["depth"], room["ceiling"]
    t = 0.1
    out = ["#version 3.7;\n", "global_settings { assumed_gamma 1.0 ambient_light rgb <0.35,0.35,0.35> }\n",
           "background { rgb <0,0,0> }\n"]
    # Area light under the ceiling and a weaker one in a corner: soft shadows, uneven light on the walls.
    out.append("light_source { <%.3f,%.3f,%.3f> rgb <0.85,0.85,0.80> area_light <1.2,0,0>, <0,1.2,0>, 4, 4 adaptive 1"
               " circular orient }\n" % (w / 2, d / 2, c - 0.15))
    out.append("light_source { <%.3f,%.3f,%.3f> rgb <0.30,0.30,0.32> shadowless }\n" % (0.4 * w, 0.3 * d, 0.6 * c))
    out.append("box { <0,0,-%.3f>, <%.6f,%.6f,0> texture { %s } }\n" % (t, w, d, TEXTURES["floor"]))
    out.append("box { <0,0,%.6f>, <%.6f,%.6f,%.6f> texture { %s } }\n" % (c, w, d, c + t, TEXTURES["ceiling"]))
    for lo, hi in (((-t, -t, 0), (0, d + t, c)), ((w, -t, 0), (w + t, d + t, c)),
                   ((0, -t, 0), (w, 0, c)), ((0, d, 0), (w, d + t, c))):
        out.append("box { %s, %s texture { %s } }\n" % (vec(lo), vec(hi), TEXTURES["wall"]))
    for obj in truth["objects"]:
        cls = obj["class"]
        for part in obj["parts"]:
            tex = texture_for(cls)
            if cls == "windowsill" and part["half_size"][1] <= 0.006:  # the pane: what the window shows
                tex = TEXTURES["window"]
            out.append(part_pov(part, tex))
    return "".join(out)


def camera_pov(truth, image):
    cam = truth["camera"]
    width, height, f = cam["width"], cam["height"], cam["params"][0]
    r = image["camera_to_world"]["rotation"]
    x_c = [r[i][0] for i in range(3)]
    y_c = [r[i][1] for i in range(3)]
    z_c = [r[i][2] for i in range(3)]
    loc = image["camera_to_world"]["translation"]
    return ("camera { perspective location %s direction %s right %s up %s }\n" %
            (vec(loc), vec([f * v for v in z_c]), vec([width * v for v in x_c]), vec([-height * v for v in y_c])))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("out")
    ap.add_argument("--quality", type=int, default=9)
    ap.add_argument("--antialias", type=float, default=0.1)
    args = ap.parse_args()
    if shutil.which("povray") is None:
        sys.exit("povray_room.py: povray is not installed (apt-get install povray)")
    truth = json.load(open(os.path.join(args.scene, "truth.json")))
    cam = truth["camera"]
    if cam["params"][1] * 2 != cam["width"] or cam["params"][2] * 2 != cam["height"] or any(cam["params"][3:]):
        sys.exit("povray_room.py: only a centred, distortion-free camera is rendered (%s)" % cam)
    images_dir = os.path.join(args.out, "images")
    os.makedirs(images_dir, exist_ok=True)
    pov_dir = os.path.join(args.out, "pov")
    os.makedirs(pov_dir, exist_ok=True)
    with open(os.path.join(pov_dir, "room.inc"), "w") as fp:
        fp.write(scene_pov(truth))
    for k, image in enumerate(truth["images"]):
        name = os.path.splitext(image["name"])[0] + ".png"
        pov = os.path.join(pov_dir, "view_%04d.pov" % k)
        with open(pov, "w") as fp:
            fp.write('#include "room.inc"\n' + camera_pov(truth, image))
        tmp = os.path.join(images_dir, "." + name)
        cmd = ["povray", "+I" + pov, "+O" + tmp, "+FN", "+W%d" % cam["width"], "+H%d" % cam["height"], "-D",
               "+Q%d" % args.quality, "+L" + pov_dir, "-GA"]
        if args.antialias > 0:
            cmd += ["+A%.3f" % args.antialias, "+R2"]
        res = subprocess.run(cmd, capture_output=True, text=True)
        if res.returncode != 0 or not os.path.exists(tmp):
            sys.exit("povray_room.py: povray failed on %s: %s" % (pov, res.stderr[-2000:]))
        os.replace(tmp, os.path.join(images_dir, name))
        image["name"] = name
        print("povray_room: %d/%d %s" % (k + 1, len(truth["images"]), name), flush=True)
    truth["renderer"] = "povray"
    with open(os.path.join(args.out, ".truth.json"), "w") as fp:
        json.dump(truth, fp, indent=1)
    os.replace(os.path.join(args.out, ".truth.json"), os.path.join(args.out, "truth.json"))
    scan = os.path.join(args.scene, "scan.ply")
    if os.path.exists(scan):
        shutil.copyfile(scan, os.path.join(args.out, "scan.ply"))


if __name__ == "__main__":
    main()
