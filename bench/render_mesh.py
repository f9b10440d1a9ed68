#!/usr/bin/env python3
"""Renders a metric mesh (WS/metric/mesh.ply as `metricsfm mesh` writes it: binary PLY, float
x y z [value], uchar red green blue, faces as uchar-counted int lists) to a PNG with POV-Ray
(Debian's povray), from above a corner of the room, for docs/gallery.
Usage: bench/render_mesh.py MESH.ply OUT.png [--width 1000] [--height 750]"""
import argparse
import os
import struct
import subprocess
import sys
import tempfile

TYPES = {"char": "b", "uchar": "B", "short": "h", "ushort": "H", "int": "i", "uint": "I", "float": "f", "double": "d",
         "int8": "b", "uint8": "B", "int16": "h", "uint16": "H", "int32": "i", "uint32": "I", "float32": "f", "float64": "d"}


def read_mesh(path):
    data = open(path, "rb").read()
    end = data.index(b"end_header") + len(b"end_header")
    end = data.index(b"\n", end) + 1
    header = data[:end].decode("latin1").splitlines()
    if "format binary_little_endian 1.0" not in header:
        sys.exit(f"{path}: only binary little endian PLY is read")
    elements, current = [], None
    for line in header:
        w = line.split()
        if w[:1] == ["element"]:
            current = {"name": w[1], "count": int(w[2]), "props": []}
            elements.append(current)
        elif w[:1] == ["property"]:
            current["props"].append(w[1:])
    offset, verts, colours, faces = end, [], [], []
    for el in elements:
        if el["name"] == "vertex":
            fmt = "<" + "".join(TYPES[p[0]] for p in el["props"])
            names = [p[-1] for p in el["props"]]
            size = struct.calcsize(fmt)
            for i in range(el["count"]):
                rec = dict(zip(names, struct.unpack_from(fmt, data, offset + i * size)))
                verts.append((rec["x"], rec["y"], rec["z"]))
                colours.append((rec.get("red", 200), rec.get("green", 200), rec.get("blue", 200)))
            offset += el["count"] * size
        elif el["name"] == "face":
            count_t, index_t = TYPES[el["props"][0][1]], TYPES[el["props"][0][2]]
            csize, isize = struct.calcsize(count_t), struct.calcsize(index_t)
            for _ in range(el["count"]):
                n = struct.unpack_from("<" + count_t, data, offset)[0]
                idx = struct.unpack_from("<" + index_t * n, data, offset + csize)
                offset += csize + n * isize
                for k in range(1, n - 1):
                    faces.append((idx[0], idx[k], idx[k + 1]))
    return verts, colours, faces


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mesh")
    ap.add_argument("png")
    ap.add_argument("--width", type=int, default=1000)
    ap.add_argument("--height", type=int, default=750)
    a = ap.parse_args()
    verts, colours, faces = read_mesh(a.mesh)
    xs, ys, zs = zip(*verts)
    lo, hi = (min(xs), min(ys), min(zs)), (max(xs), max(ys), max(zs))
    c = [(l + h) / 2 for l, h in zip(lo, hi)]
    span = max(hi[0] - lo[0], hi[1] - lo[1])
    with tempfile.TemporaryDirectory() as tmp:
        pov = os.path.join(tmp, "mesh.pov")
        with open(pov, "w") as f:
            # POV-Ray is left-handed with y up: the model's z (up) becomes POV's y.
            f.write('#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\nbackground { rgb <1, 1, 1> }\n')
            f.write(f"camera {{ location <{c[0] - 0.9 * span}, {hi[2] + 1.1 * span}, {c[1] - 1.0 * span}> "
                    f"look_at <{c[0]}, {0.3 * hi[2]}, {c[1]}> angle 55 right x*{a.width}/{a.height} }}\n")
            f.write(f"light_source {{ <{c[0] - span}, {hi[2] + 2 * span}, {c[1] - span}> rgb 1.0 }}\n")
            f.write(f"light_source {{ <{c[0] + span}, {hi[2] + span}, {c[1] + span}> rgb 0.5 shadowless }}\n")
            f.write("mesh2 {\n vertex_vectors { %d,\n" % len(verts))
            f.write(",\n".join(f"<{x:.4f},{z:.4f},{y:.4f}>" for x, y, z in verts))
            f.write("\n }\n texture_list { %d,\n" % len(colours))
            f.write(",\n".join(f"texture{{pigment{{rgb <{r / 255:.3f},{g / 255:.3f},{b / 255:.3f}>}} finish{{ambient 0.35 diffuse 0.65}}}}"
                               for r, g, b in colours))
            f.write("\n }\n face_indices { %d,\n" % len(faces))
            f.write(",\n".join(f"<{i},{j},{k}>,{i},{j},{k}" for i, j, k in faces))
            f.write("\n }\n}\n")
        subprocess.run(["povray", f"+I{pov}", f"+O{a.png}", f"+W{a.width}", f"+H{a.height}", "+A0.3", "-D", "+FN"],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    print(f"render_mesh: {len(verts)} vertices, {len(faces)} triangles -> {a.png}")


if __name__ == "__main__":
    main()
