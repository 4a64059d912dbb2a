#!/usr/bin/env python3
"""Writes the LIGGGHTS twin of a dosekit fig8 case: bed.data (from dosekit's bed.csv),
hopper.stl (the same walls: two square frustum stages and the box sides) and gate.stl (the
a x a square that shuts the outlet at z = 0, as dosekit's gate polygon).
usage: make_liggghts_inputs.py BED.csv OUTDIR [width=0.035 stage1_out=0.022 orifice=0.010 stage_h=0.004]"""
import csv, math, os, sys

bed, out = sys.argv[1], sys.argv[2]
w, b, a, hs = (float(x) for x in (sys.argv[3:7] if len(sys.argv) >= 7 else (0.035, 0.022, 0.010, 0.004)))
os.makedirs(out, exist_ok=True)
rows = list(csv.DictReader(open(bed)))
zmax = max(float(r["z_m"]) for r in rows) + 0.01
with open(os.path.join(out, "bed.data"), "w") as f:
    f.write("dosekit bed\n\n%d atoms\n1 atom types\n\n" % len(rows))
    f.write("%.9g %.9g xlo xhi\n%.9g %.9g ylo yhi\n%.9g %.9g zlo zhi\n\nAtoms\n\n"
            % (-w / 2 - 0.002, w / 2 + 0.002, -w / 2 - 0.002, w / 2 + 0.002, -0.05, zmax))
    for i, r in enumerate(rows, 1):  # atom-ID atom-type diameter density x y z
        f.write("%d 1 %s 2900 %s %s %s\n" % (i, r["d_m"], r["x_m"], r["y_m"], r["z_m"]))

def quad(p):  # two triangles
    return [(p[0], p[1], p[2]), (p[0], p[2], p[3])]

def frustum(s0, z0, s1, z1):
    h0, h1 = s0 / 2, s1 / 2
    faces = [[(h0, -h0, z0), (h0, h0, z0), (h1, h1, z1), (h1, -h1, z1)],
             [(-h0, h0, z0), (-h0, -h0, z0), (-h1, -h1, z1), (-h1, h1, z1)],
             [(h0, h0, z0), (-h0, h0, z0), (-h1, h1, z1), (h1, h1, z1)],
             [(-h0, -h0, z0), (h0, -h0, z0), (h1, -h1, z1), (-h1, -h1, z1)]]
    return [t for q in faces for t in quad(q)]

tris = frustum(a, 0.0, b, hs) + frustum(b, hs, w, 2 * hs) + frustum(w, 2 * hs, w, zmax)
ha = a / 2
gate = quad([(-ha, -ha, 0.0), (ha, -ha, 0.0), (ha, ha, 0.0), (-ha, ha, 0.0)])
for name, tt in (("hopper", tris), ("gate", gate)):
    with open(os.path.join(out, name + ".stl"), "w") as f:
        f.write("solid %s\n" % name)
        for t in tt:
            f.write(" facet normal 0 0 0\n  outer loop\n")
            for v in t:
                f.write("   vertex %.9g %.9g %.9g\n" % v)
            f.write("  endloop\n endfacet\n")
        f.write("endsolid %s\n" % name)
print("wrote %d grains, %d + %d triangles to %s" % (len(rows), len(tris), len(gate), out))
