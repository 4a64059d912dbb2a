#!/usr/bin/env python3
"""Instructions per call of flightlib entry points from a callgrind output file.

For every call edge into a function, callgrind records the call count and the inclusive cost
(instructions of the function and everything it calls). Summed over all call sites of an entry
point, inclusive Ir / calls is its cost per call. Usage: callgrind_table.py callgrind.out
"""
import re
import sys

ENTRY_POINTS = [
    ("kirya_flow", r"dosekit::flight::kirya_flow<{T}>\("),
    ("kirya_exit_velocity", r"dosekit::flight::kirya_exit_velocity<{T}>\("),
    ("beverloo_mass_rate", r"dosekit::flight::beverloo_mass_rate<{T}>\("),
    ("dla_configure", r"dosekit::flight::dla_configure<{T}>\("),
    ("dla_state", r"dosekit::flight::dla_state<{T}>\("),
    ("dla_empty_time", r"dosekit::flight::dla_empty_time<{T}>\("),
    ("time_to_deliver (4-point profile)", r"dosekit::flight::time_to_deliver<{T}>\("),
    ("DoseEstimator::update (one tick)", r"dosekit::flight::DoseEstimator<{T}>::update\("),
]
TYPES = [("float", "float"), ("double", "double"), ("Fix64", "dosekit::flight::Fix64")]
NAME = re.compile(r"^c?fn=\((\d+)\)(?: (.*))?$")


def parse(path):
    names, calls, cost = {}, {}, {}
    target = None
    pending = None
    with open(path, errors="replace") as f:
        for line in f:
            line = line.rstrip("\n")
            if pending is not None:
                fields = line.split()
                cost[pending] = cost.get(pending, 0) + int(fields[-1])
                pending = None
                continue
            m = NAME.match(line)
            if m:
                fid, name = m.group(1), m.group(2)
                if name:
                    names[fid] = name
                if line.startswith("cfn="):
                    target = fid
                continue
            if line.startswith("calls=") and target is not None:
                calls[target] = calls.get(target, 0) + int(line[6:].split()[0])
                pending = target
    return {names[k]: (calls[k], cost.get(k, 0)) for k in calls if k in names}


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    table = parse(sys.argv[1])
    print("| entry point | float (Ir/call) | double (Ir/call) | Fix64 (Ir/call) |")
    print("|---|---:|---:|---:|")
    for label, pattern in ENTRY_POINTS:
        cells = []
        for _, spelled in TYPES:
            rx = re.compile(pattern.format(T=re.escape(spelled)))
            hits = [(c, ir) for name, (c, ir) in table.items() if rx.search(name)]
            n = sum(c for c, _ in hits)
            cells.append(f"{sum(ir for _, ir in hits) / n:.0f}" if n else "-")
        print(f"| {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
