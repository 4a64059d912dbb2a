#!/usr/bin/env python3
"""Worst-case Cortex-M7 instructions per call of flightlib's per-tick entry points, checked
against budgets.

Runs the image tests/baremetal/m7_worst_case_image.cpp under qemu-system-arm with
-icount shift=6 (every guest instruction advances virtual time by 64 ns; the image reads SysTick
around each call), reads its "wcet <entry> <type> <instructions>" lines and prints them as a
table with their budgets.

  instruction_report.py --qemu CMD... --image ELF --budgets FILE
Budgets file: lines "<entry> <type> <instructions>" ('#' comments). Exit status 1 when an entry
exceeds its budget, has no budget, a budget names an entry the image no longer measures, or the
image did not run to its end.
"""
import argparse
import pathlib
import subprocess
import sys


def read_budgets(path):
    budgets = {}
    for number, line in enumerate(pathlib.Path(path).read_text().splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        fields = line.split()
        if len(fields) != 3 or not fields[2].isdigit():
            sys.exit(f"{path}:{number}: expected '<entry> <type> <instructions>', got '{line}'")
        budgets[(fields[0], fields[1])] = int(fields[2])
    return budgets


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--qemu", required=True, help="qemu-system-arm command (;-separated)")
    ap.add_argument("--image", required=True)
    ap.add_argument("--budgets", required=True)
    args = ap.parse_args()
    cmd = args.qemu.split(";") + ["-icount", "shift=6", "-kernel", args.image]
    run = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    output = run.stdout + run.stderr  # semihosting writes to stderr
    measured = {}
    done = False
    for line in output.splitlines():
        fields = line.split()
        if fields[:2] == ["wcet", "done"]:
            done = True
        elif len(fields) == 4 and fields[0] == "wcet" and fields[3].isdigit():
            measured[(fields[1], fields[2])] = int(fields[3])
    if run.returncode != 0 or not done:
        print(output)
        sys.exit(f"image exited with {run.returncode} before 'wcet done'")
    budgets = read_budgets(args.budgets)
    failures = 0
    print("| entry point | type | worst-case M7 instructions | budget | |")
    print("|---|---|---:|---:|---|")
    for key, count in measured.items():
        budget = budgets.get(key)
        if budget is None:
            verdict = "NO BUDGET"
            failures += 1
        elif count > budget:
            verdict = "OVER"
            failures += 1
        else:
            verdict = "ok"
        print(f"| {key[0]} | {key[1]} | {count} | {budget if budget is not None else '-'} | "
              f"{verdict} |")
    for key in budgets:
        if key not in measured:
            print(f"| {key[0]} | {key[1]} | not measured | {budgets[key]} | STALE BUDGET |")
            failures += 1
    print(f"{len(measured)} entry points, {failures} over budget, unbudgeted or stale")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
