#!/usr/bin/env python3
"""Writes the estimator's example inputs (deterministic; rerun to reproduce them exactly):

  example_table.csv  flow rate against gravity from the square-root law
                     rate = R_REF * sqrt(g / G0), at 9 gravity levels 0.05 g0 .. 3 g0
                     (a stand-in with the shape of a ground_dem table; it is NOT DEM data)
  example_log.csv    a 100 Hz sensor log of one dose at Mars gravity: true flow
                     C_TRUE * R_REF * sqrt(g / G0) while the gate is open (from 0.5 s), a
                     blockage from 3.0 s to 4.0 s, load-cell noise N(0, 1 g), accelerometer
                     noise N(0, 0.05 m/s^2), seed 2026; 8 s long.

Truth for the log (used by tests/cli/test_estimator_cli.cpp): flow 0.85 * 0.039 *
sqrt(3.71 / 9.80665) kg/s; the 0.2 kg dose completes at 0.5 + 1.0 + 0.2 / flow s (the 1 s
blockage delays it).

Usage: python3 tests/data/estimator/make_examples.py
"""
import math
import os
import random

G0 = 9.80665
R_REF = 0.039      # kg/s at g0 (a 10 mm orifice of 1 mm grains, Kirya scale)
C_TRUE = 0.85      # the model over-predicts by 18 %: the estimator must learn it
MARS = 3.71
TICK = 0.01
HERE = os.path.dirname(os.path.abspath(__file__))


def write_table():
    levels = [0.05, 0.1, 0.16, 0.25, 0.38, 0.6, 1.0, 2.0, 3.0]
    with open(os.path.join(HERE, "example_table.csv"), "w") as f:
        f.write("g_m_s2,mass_rate_kg_s\n")
        for x in levels:
            g = x * G0
            f.write("%.17g,%.17g\n" % (g, R_REF * math.sqrt(g / G0)))


def write_log():
    rng = random.Random(2026)
    mass = 0.0
    flow_before = 0.0
    with open(os.path.join(HERE, "example_log.csv"), "w") as f:
        f.write("t_s,accel_m_s2,mass_kg,gate,vibrator\n")
        for i in range(0, 801):
            t = i * TICK
            gate = t >= 0.5 - 1e-9
            blocked = 3.0 - 1e-9 <= t < 4.0 - 1e-9
            mass += flow_before * TICK
            flow = C_TRUE * R_REF * math.sqrt(MARS / G0) if gate and not blocked else 0.0
            flow_before = flow
            f.write("%.2f,%.6f,%.7f,%d,0\n" % (t, MARS + rng.gauss(0, 0.05),
                                              mass + rng.gauss(0, 1e-3), int(gate)))


if __name__ == "__main__":
    write_table()
    write_log()
