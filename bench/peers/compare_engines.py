#!/usr/bin/env python3
"""The native / LIGGGHTS side by side of engines_side_by_side.sh: per scenario and g, each
engine's steady-window rate (when one qualifies) and its mean rate over the same discharged-
mass interval, read from the runs' discharge.csv, and the LIGGGHTS / native ratios.
usage: compare_engines.py WORK SCENARIO..."""
import csv, json, math, os, sys

# Mass interval (fractions of the settled bed's mass) over which the mean rate is taken:
# after the start-up, before the end of each run (fig8 empties; silo runs 0.35 s sqrt(g0/g)).
INTERVAL = {"fig8": (0.10, 0.60), "silo": (0.04, 0.16), "silo-deep": (0.04, 0.30),
            "fig8-head": (0.05, 0.25)}


def curve(path):
    with open(path) as f:
        return [(float(r["t_s"]), float(r["mass_kg"])) for r in csv.DictReader(f)]


def mean_rate(points, m_lo, m_hi):
    t_lo = next((t for t, m in points if m >= m_lo), math.nan)
    t_hi = next((t for t, m in points if m >= m_hi), math.nan)
    return (m_hi - m_lo) / (t_hi - t_lo)


work = sys.argv[1]
print("| scenario | g/g0 | native steady (kg/s) | LIGGGHTS steady (kg/s) | ratio | native mean (kg/s) | LIGGGHTS mean (kg/s) | ratio |")
print("|---|---|---|---|---|---|---|---|")
for sc in sys.argv[2:]:
    lo, hi = INTERVAL[sc]
    for gr in ("1", "0.38", "0.16"):
        res = {}
        for eng in ("native", "liggghts"):
            base = os.path.join(work, "%s-%s-%s" % (sc, gr, eng))
            j = json.load(open(base + ".json"))
            m0 = j["mass_initial_kg"]
            steady = j["steady"]["mass_rate_kg_s"] if j["steady"] else None
            res[eng] = (steady, mean_rate(curve(os.path.join(base, "discharge.csv")), lo * m0, hi * m0))
        (sn, mn), (sl, ml) = res["native"], res["liggghts"]
        fmt = lambda v: "—" if v is None else "%.4g" % v
        ratio_s = "—" if sn is None or sl is None else "%.3f" % (sl / sn)
        print("| %s | %s | %s | %s | %s | %.4g | %.4g | %.3f |" % (sc, gr, fmt(sn), fmt(sl), ratio_s, mn, ml, ml / mn))
    print("(mean rate between %g %% and %g %% of the bed's mass discharged)" % (100 * lo, 100 * hi))
