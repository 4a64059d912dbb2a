#!/usr/bin/env python3
"""Worst-case stack of every flightlib entry point on the target, checked against budgets.

Reads the GCC call-graph files (-fcallgraph-info=su: one .ci per object, VCG format: a node per
function with its frame size, an edge per call) of flightlib, and the library's global symbols
(nm), and for each public entry point (a global function in dosekit::flight, not in ::detail)
sums the frames along its deepest call path. Calls that leave flightlib (libm: sqrt, tan ...)
are external: their frames are not in the .ci files. With --elf, they are taken from the
disassembly of a linked image instead (objdump next to nm): every SP decrement in the function
(push, vpush, sub sp, pre-indexed store) is summed -- an upper bound when shrink-wrapping puts
pushes on separate paths -- and its bl/b.w callees followed. Without --elf the externals count 0
and are only listed. The bare-metal image also measures the real high-water mark at run time
(flight_vectors_image.cpp).

  stack_report.py --ci-dir DIR --nm NM --lib LIB [--elf IMAGE]... [--budgets FILE] [--markdown]

Exit status 1 when an entry point exceeds its budget, has a dynamic frame, recursion or an
indirect call; 0 otherwise. Budgets file: lines "<regex> <bytes> [indirect]" matched
(re.search) against the demangled name (c++filt: template instances carry their return type); the first match wins;
"default <bytes>" applies to the rest; "indirect" accepts indirect calls (e.g. an installable
handler, whose stack is the integrator's to budget).
"""
import argparse
import pathlib
import re
import subprocess
import sys

NODE = re.compile(r'node: \{ title: "([^"]*)" label: "([^"]*)"')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]*)" targetname: "([^"]*)"')
FRAME = re.compile(r'\\n(\d+) bytes \(([a-z,]+)\)$')


def symbol(title):
    """'/path/file.cpp:_ZN...' -> '_ZN...' (mangled names contain no ':')."""
    return title.rsplit(":", 1)[-1]


def parse_ci(files):
    frames = {}  # mangled -> (bytes, qualifier, demangled)
    calls = {}  # mangled -> set of mangled callees
    for path in files:
        text = path.read_text(errors="replace")
        for title, label in NODE.findall(text):
            m = FRAME.search(label)
            if not m:
                continue  # a declaration only (external or built-in callee)
            name = symbol(title)
            size, qual = int(m.group(1)), m.group(2)
            demangled = label.split("\\n", 1)[0]
            old = frames.get(name)
            if old is None or size > old[0]:
                frames[name] = (size, qual, demangled)
        for src, dst in EDGE.findall(text):
            calls.setdefault(symbol(src), set()).add(symbol(dst))
    return frames, calls


def entry_points(nm, lib):
    out = subprocess.run([nm, "-g", "--defined-only", lib], check=True, capture_output=True,
                         text=True).stdout
    names = set()
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in "TW" and parts[2].startswith("_ZN7dosekit6flight"):
            if "6detail" not in parts[2]:
                names.add(parts[2])
    return names


FUNC = re.compile(r"^[0-9a-f]+ <([^>]+)>:$")
PUSH = re.compile(r"\t(?:push|stmdb)(?:\.w)?\t(?:sp!, )?\{([^}]*)\}")
VPUSH = re.compile(r"\t(?:vpush|vstmdb)(?:\.\d+)?\t(?:sp!, )?\{([^}]*)\}")
SUBSP = re.compile(r"\tsub(?:s|w|\.w)?\tsp, (?:sp, )?#(\d+)")
PREINDEX = re.compile(r"\tstr(?:d)?(?:\.w)?\t[^\[]*\[sp, #-(\d+)\]!")
CALL = re.compile(r"\t(?:bl|blx|b\.w|b)\t[0-9a-f]+ <([^>+]+)>$")


def count_regs(text, width):
    n = 0
    for part in text.split(","):
        part = part.strip()
        m = re.match(r"([a-z]+)(\d+)-[a-z]+(\d+)$", part)
        n += int(m.group(3)) - int(m.group(2)) + 1 if m else 1
    return n * width


def image_frames(objdump, elf):
    """{name: (frame bytes, callees)} for every function of a linked Arm image."""
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", elf], check=True,
                         capture_output=True, text=True).stdout
    funcs, name = {}, None
    for line in out.splitlines():
        m = FUNC.match(line)
        if m:
            name = m.group(1)
            funcs[name] = [0, set()]
            continue
        if name is None:
            continue
        f = funcs[name]
        if m := PUSH.search(line):
            f[0] += count_regs(m.group(1), 4)
        elif m := VPUSH.search(line):
            f[0] += count_regs(m.group(1), 8 if "d" in m.group(1) else 4)
        elif m := SUBSP.search(line):
            f[0] += int(m.group(1))
        elif m := PREINDEX.search(line):
            f[0] += int(m.group(1))
        if (m := CALL.search(line)) and m.group(1) != name:
            f[1].add(m.group(1))
    return {k: (v[0], v[1]) for k, v in funcs.items()}


def image_worst(name, image, problems, stack=()):
    """Worst-case stack of an external function from the image's disassembly."""
    if image is None or name not in image:
        return 0
    if name in stack:
        problems.add("recursion through " + name)
        return 0
    frame, callees = image[name]
    return frame + max((image_worst(c, image, problems, stack + (name,)) for c in callees),
                       default=0)


def worst_case(name, frames, calls, problems, image=None, stack=()):
    """(bytes, path, externals) of the deepest path from `name` (bounded: no recursion)."""
    if name in stack:
        problems.add("recursion through " + name)
        return 0, [], set()
    if name not in frames:
        return image_worst(name, image, problems), [name], {name}
    size, qual, _ = frames[name]
    if qual != "static":
        problems.add(f"{qual} frame in {name}")
    best, best_path, externals = 0, [], set()
    for callee in sorted(calls.get(name, ())):
        if callee == "__indirect_call":
            problems.add("indirect call in " + name)
            continue
        b, p, e = worst_case(callee, frames, calls, problems, image, stack + (name,))
        externals |= e
        if b > best:
            best, best_path = b, p
    return size + best, [name] + best_path, externals


def load_budgets(path):
    rules, default = [], 512
    if path:
        for number, line in enumerate(pathlib.Path(path).read_text().splitlines(), 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            words = line.split()
            indirect = words[-1] == "indirect"
            if indirect:
                words = words[:-1]
            if len(words) != 2 or not words[1].isdigit():
                sys.exit(f"{path}:{number}: expected '<regex> <bytes> [indirect]'")
            if words[0] == "default":
                default = int(words[1])
            else:
                rules.append((re.compile(words[0]), int(words[1]), indirect))
    return rules, default


def demangle(names, nm):
    """Mangled -> demangled (without return type) with the c++filt next to nm."""
    cxxfilt = re.sub(r"nm$", "c++filt", nm)
    out = subprocess.run([cxxfilt], input="\n".join(names), check=True, capture_output=True,
                         text=True).stdout.splitlines()
    return {n: d.replace("dosekit::flight::", "") for n, d in zip(names, out)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ci-dir", required=True)
    ap.add_argument("--nm", required=True)
    ap.add_argument("--lib", required=True)
    ap.add_argument("--elf", action="append", default=[],
                    help="linked image(s): take external callees' frames from them")
    ap.add_argument("--budgets")
    ap.add_argument("--markdown", action="store_true", help="print the table for the docs")
    args = ap.parse_args()

    ci_files = sorted(pathlib.Path(args.ci_dir).rglob("*.ci"))
    if not ci_files:
        print(f"no .ci files under {args.ci_dir} (built without -fcallgraph-info=su?)")
        return 1
    frames, calls = parse_ci(ci_files)
    entries = entry_points(args.nm, args.lib) & frames.keys()
    names = demangle(sorted(entries), args.nm)
    entries = sorted(entries, key=lambda n: names[n])
    if not entries:
        print("no flightlib entry points found")
        return 1
    rules, default = load_budgets(args.budgets)
    image = None
    for elf in args.elf:
        image = {**(image or {}), **image_frames(re.sub(r"nm$", "objdump", args.nm), elf)}

    failures = 0
    rows = []
    for name in entries:
        problems = set()
        total, path, externals = worst_case(name, frames, calls, problems, image)
        demangled = names[name]
        budget, indirect_ok = next(((b, i) for r, b, i in rules if r.search(demangled)),
                                   (default, False))
        if indirect_ok:
            problems = {p for p in problems if not p.startswith("indirect call")}
        ok = total <= budget and not problems
        failures += 0 if ok else 1
        rows.append((demangled, frames[name][0], total, budget, ok,
                     sorted(e for e in externals if not e.startswith("_ZN7dosekit")), problems))

    if args.markdown:
        print("| entry point | own frame (B) | worst case (B) | budget (B) | external calls |")
        print("|---|---:|---:|---:|---|")
        for fn, own, total, budget, ok, ext, _ in rows:
            print(f"| `{fn}` | {own} | {total} | {budget} | {', '.join(ext) or '-'} |")
    else:
        for fn, own, total, budget, ok, ext, problems in rows:
            flag = "ok  " if ok else "OVER"
            note = ("; " + "; ".join(sorted(problems))) if problems else ""
            print(f"{flag} {total:5d} / {budget:4d} B  (own {own:4d})  {fn}"
                  f"{'  ext: ' + ','.join(ext) if ext else ''}{note}")
        print(f"{len(rows)} entry points, {failures} over budget or unbounded")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
