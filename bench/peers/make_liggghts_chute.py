#!/usr/bin/env python3
"""Writes chute.data, the LIGGGHTS twin of a warmed dosekit chute state (the CSV written by
`bench_dem_chute ... STATE STATE.csv`: x,y,z,vx,vy,vz,wx,wy,wz,d,frozen): atoms of type 1
(moving) and 2 (the frozen base), density 1, in the 40 x 20 periodic cell.
usage: make_liggghts_chute.py STATE.csv OUTDIR [lx=40 ly=20]"""
import csv, os, sys

src, out = sys.argv[1], sys.argv[2]
lx, ly = (float(v) for v in (sys.argv[3:5] if len(sys.argv) >= 5 else (40, 20)))
rows = list(csv.DictReader(open(src)))
zlo = min(float(r["z"]) for r in rows) - 1.0
zhi = max(float(r["z"]) for r in rows) + 40.0  # room for grains thrown up (boundary f in z)
os.makedirs(out, exist_ok=True)
with open(os.path.join(out, "chute.data"), "w") as f:
    f.write("dosekit chute state\n\n%d atoms\n2 atom types\n\n" % len(rows))
    f.write("0 %.9g xlo xhi\n0 %.9g ylo yhi\n%.9g %.9g zlo zhi\n\nAtoms\n\n" % (lx, ly, zlo, zhi))
    for i, r in enumerate(rows, 1):  # atom-ID atom-type diameter density x y z
        f.write("%d %d %s 1 %s %s %s\n" % (i, 2 if r["frozen"] == "1" else 1, r["d"],
                                           r["x"], r["y"], r["z"]))
    f.write("\nVelocities\n\n")
    for i, r in enumerate(rows, 1):  # atom-ID vx vy vz wx wy wz
        f.write("%d %s %s %s %s %s %s\n" % (i, r["vx"], r["vy"], r["vz"], r["wx"], r["wy"], r["wz"]))
print("%d atoms (%d frozen) -> %s" % (len(rows), sum(r["frozen"] == "1" for r in rows),
                                      os.path.join(out, "chute.data")))
