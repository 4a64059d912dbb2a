#!/usr/bin/env python3
"""Processor-in-the-loop check of the cross-arm-none-eabi preset: one short profile through
`dosekit hil replay --flight-target cortex-m7` (the dosekit-flight-m7 image under
qemu-system-arm) on each line (`--pil-link uart`, the board's UART0, and `semihosting`, the
same COBS bytes through host FIFOs), which must pass, and the same replay against the host
flight process: the trace's telemetry columns must be bit-identical (written with %.17g, so
equal text is equal bits).

  run_pil_replay.py --dosekit CLI --qemu QEMU --image ELF --profile (NAME | FILE.csv) --out DIR
                    [--links uart,semihosting]
(a built-in profile name, or a CSV file: a path ending in .csv).
Exit 0 pass, 1 fail, 77 skipped (no qemu-system-arm, or no host dosekit: the bench is a host
program, built by the dev preset), with the reason on stdout.
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys

SKIP = 77
COLUMNS = ["mass_est_kg", "flow_est_kg_s", "flow_sigma_kg_s", "ttd_est_s", "ttd_sigma_s",
           "health", "tm_received", "gate_open"]


def replay(args, target, out, link=None):
    profile = ["--profile-csv" if args.profile.endswith(".csv") else "--profile", args.profile]
    cmd = [args.dosekit, "hil", "replay", *profile, "--out", out, "--json", "--flight-target",
           target]
    if target == "cortex-m7":
        cmd += ["--qemu", args.qemu, "--flight-image", args.image, "--pil-link", link]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=240)
    print(" ".join(cmd), "->", r.returncode)
    if r.returncode != 0:
        print(r.stdout[-2000:], r.stderr[-2000:])
        return None
    return json.loads(r.stdout)


def telemetry(path):
    with open(path, newline="") as f:
        return [[row[c] for c in COLUMNS] for row in csv.DictReader(f)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    for name in ("--dosekit", "--qemu", "--image", "--profile", "--out"):
        ap.add_argument(name, required=True)
    ap.add_argument("--links", default="uart,semihosting")
    args = ap.parse_args()
    qemu = shutil.which(args.qemu) if not os.path.isabs(args.qemu) else args.qemu
    if not qemu or not os.access(qemu, os.X_OK):
        print(f"SKIPPED: {args.qemu} not found (install the Debian package qemu-system-arm)")
        return SKIP
    if not os.access(args.dosekit, os.X_OK):
        print(f"SKIPPED: no host bench {args.dosekit} (build the dev preset first: "
              "cmake --preset dev && cmake --build --preset dev --target dosekit)")
        return SKIP
    args.qemu = qemu
    shutil.rmtree(args.out, ignore_errors=True)
    host = replay(args, "host", os.path.join(args.out, "host"))
    if host is None:
        return 1
    a = telemetry(os.path.join(args.out, "host", "trace.csv"))
    for link in args.links.split(","):
        out = os.path.join(args.out, "m7-" + link)
        m7 = replay(args, "cortex-m7", out, link)
        if m7 is None:
            return 1
        if m7["flight_target"] != "cortex-m7" or m7["pil_link"] != link or not m7["pass"]:
            print(f"cortex-m7 ({link}) replay did not pass:", m7.get("failures"))
            return 1
        b = telemetry(os.path.join(out, "trace.csv"))
        diff = [i for i, (x, y) in enumerate(zip(a, b)) if x != y]
        if len(a) != len(b) or diff:
            print(f"telemetry differs ({link}): {len(a)} vs {len(b)} rows, first differing tick "
                  f"{diff[0] if diff else min(len(a), len(b))}")
            return 1
        print(f"cortex-m7 over {link}: pass, {len(b)} ticks bit-identical to the host flight "
              f"process, {m7['sim_time_s']:.2f} s simulated in {m7['wall_time_s']:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
