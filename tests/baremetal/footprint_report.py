#!/usr/bin/env python3
"""Flash and RAM that each flightlib model adds to the Cortex-M7 image, checked against budgets.

For each (model, scalar type) there is an image that calls the model's entry points and a
baseline image per type that does the same input/output scaffolding without them
(footprint_image.cpp). From the linker maps (-Wl,-Map) this prints, per model and type:
  flightlib  - bytes of flash taken by input sections from libdosekit_flight.a (exact);
  added      - flash the model adds in total (image - baseline): flightlib plus the libm /
               libgcc / newlib helpers it pulls in (soft 64-bit division, tanf, errno ...);
  RAM        - .data + .bss the model adds (image - baseline).
Flash = .vectors .text .rodata .ARM.* .init_array + .data (its initial values live in flash).

  footprint_report.py --dir DIR [--budgets FILE]
Budgets file: lines "<model> <added flash bytes> <RAM bytes>" (compared for every type), and
"image:<name> <flash bytes> <RAM bytes>": the whole of image <name> (<name>.map in DIR), e.g.
the flight image dosekit-flight-m7 (RAM: .data + .bss, the 32 KiB stack apart).
Exit status 1 when a model exceeds its budget or an image/map is missing.
"""
import argparse
import pathlib
import re
import sys

MODELS = ["kirya", "beverloo", "dla", "dose_time", "dose_estimator"]
NOT_BUILT = {("dose_estimator", "Fix64")}  # instantiated for float and double only
TYPES = ["float", "double", "Fix64"]
FLASH_OUT = re.compile(r"^\.(vectors|text|rodata|ARM\.extab|ARM\.exidx|preinit_array|init_array|data)$")
RAM_OUT = re.compile(r"^\.(data|bss)$")
INPUT = re.compile(r"^\s+(?:(\S+)\s+)?0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$")
FILL = re.compile(r"^\s+\*fill\*\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)")


def parse_map(path):
    """{'flash': n, 'ram': n, 'flight_flash': n, 'flight_ram': n} from a GNU ld map file."""
    text = path.read_text(errors="replace")
    start = text.find("Linker script and memory map")
    if start < 0:
        sys.exit(f"{path}: not a GNU ld map file")
    sums = {"flash": 0, "ram": 0, "flight_flash": 0, "flight_ram": 0}
    out_section = None
    for line in text[start:].splitlines():
        if line.startswith("."):  # output section
            out_section = line.split()[0]
            continue
        fill = FILL.match(line)
        if fill and out_section is not None:  # alignment padding counts (as `size` does)
            size = int(fill.group(2), 16)
            sums["flash"] += size if FLASH_OUT.match(out_section) else 0
            sums["ram"] += size if RAM_OUT.match(out_section) else 0
            continue
        m = INPUT.match(line)
        if not m or out_section is None:
            continue
        size, origin = int(m.group(3), 16), m.group(4)
        if int(m.group(2), 16) == 0 and size == 0:
            continue
        if origin.startswith("0x") or "=" in origin:
            continue  # symbol assignments
        flight = "libdosekit_flight.a" in origin
        if FLASH_OUT.match(out_section):
            sums["flash"] += size
            if flight:
                sums["flight_flash"] += size
        if RAM_OUT.match(out_section):
            sums["ram"] += size
            if flight:
                sums["flight_ram"] += size
    return sums


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dir", required=True, help="directory with baremetal_footprint_*.map")
    ap.add_argument("--budgets")
    args = ap.parse_args()
    directory = pathlib.Path(args.dir)

    budgets = {}
    images = {}
    if args.budgets:
        for number, line in enumerate(pathlib.Path(args.budgets).read_text().splitlines(), 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            words = line.split()
            if len(words) == 3 and words[0].startswith("image:") and all(
                    w.isdigit() for w in words[1:]):
                images[words[0][len("image:"):]] = (int(words[1]), int(words[2]))
                continue
            if len(words) != 3 or words[0] not in MODELS or not all(w.isdigit() for w in words[1:]):
                sys.exit(f"{args.budgets}:{number}: expected '<model> <flash> <ram>', model in {MODELS}")
            budgets[words[0]] = (int(words[1]), int(words[2]))

    failures = 0
    print("| model | type | flightlib flash (B) | added flash (B) | added RAM (B) | budget flash / RAM (B) |")
    print("|---|---|---:|---:|---:|---:|")
    for scalar in TYPES:
        base_map = directory / f"baremetal_footprint_baseline_{scalar}.map"
        if not base_map.exists():
            sys.exit(f"missing {base_map} (build target dosekit_footprint_images)")
        base = parse_map(base_map)
        for model in MODELS:
            if (model, scalar) in NOT_BUILT:
                continue
            s = parse_map(directory / f"baremetal_footprint_{model}_{scalar}.map")
            added_flash = s["flash"] - base["flash"]
            added_ram = s["ram"] - base["ram"]
            flight_flash = s["flight_flash"] - base["flight_flash"]
            budget = "-"
            if model in budgets:
                bf, br = budgets[model]
                budget = f"{bf} / {br}"
                if added_flash > bf or added_ram > br:
                    failures += 1
                    budget += " **OVER**"
            print(f"| {model} | {scalar} | {flight_flash} | {added_flash} | {added_ram} | {budget} |")
    if images:
        print()
        print("| image | flash (B) | RAM (B) | flightlib flash (B) | budget flash / RAM (B) |")
        print("|---|---:|---:|---:|---:|")
    for name, (bf, br) in sorted(images.items()):
        path = directory / f"{name}.map"
        if not path.exists():
            sys.exit(f"missing {path} (build target {name})")
        s = parse_map(path)
        budget = f"{bf} / {br}"
        if s["flash"] > bf or s["ram"] > br:
            failures += 1
            budget += " **OVER**"
        print(f"| {name} | {s['flash']} | {s['ram']} | {s['flight_flash']} | {budget} |")
    if failures:
        print(f"{failures} footprint(s) over budget")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
