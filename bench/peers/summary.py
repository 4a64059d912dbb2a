#!/usr/bin/env python3
"""The summary line of the side-by-side scripts (run_side_by_side.sh, run_chute_side_by_side.sh).
usage: summary.py D1 D2 L1 L2 -- particle-steps/s of dosekit on 1 and 2 threads and LIGGGHTS on
1 and 2 ranks; an empty argument is a run that did not happen (printed as '-')."""
import sys

d1, d2, l1, l2 = (float(v) if v else None for v in (sys.argv[1:5] + [""] * 4)[:4])


def f(v):
    return "%.4g" % v if v else "-"


def r(a, b):
    return "%.2f" % (a / b) if a and b else "-"


print("summary (particle-steps/s): dosekit 1 thread %s, 2 threads %s (speed-up %s); "
      "LIGGGHTS 1 rank %s, 2 ranks %s (speed-up %s); dosekit/LIGGGHTS %s at 1, %s at 2"
      % (f(d1), f(d2), r(d2, d1), f(l1), f(l2), r(l2, l1), r(d1, l1), r(d2, l2)))
