#!/bin/sh
# The same 30,000-grain case on both engines: dosekit on 1 and 2 threads, LIGGGHTS on 1 and 2
# MPI ranks (`dem run --engine liggghts --ranks N`), from one bed; prints particle-steps/s
# (whole run, from each JSON; and LIGGGHTS' own loop rate from its log), the speed-ups, and
# LIGGGHTS' memory per rank.
# usage: bench/peers/engines_scaling.sh BUILD_DIR
#   WORK=DIR keeps the bed (default ${TMPDIR:-/tmp}/dosekit_scaling).
# The case: a silo, 40 mm box, 10 mm outlet, 30,000 grains of 1 mm (sd 10 %, max/min 1.6),
# kn = kt = 1e3 N/m, e = 0.5, mu = 0.6, dt auto (t_c/25). The bed: dosekit's insertion lattice
# after 0.15 s of settling with the gate shut (once). Each timed run starts from it, opens the
# gate at the first settle check and discharges for 0.02 s.
set -eu
build=${1:?usage: engines_scaling.sh BUILD_DIR}
exe=$build/cli/dosekit
[ -x "$exe" ] || { echo "engines_scaling.sh: $exe not found" >&2; exit 2; }
work=${WORK:-${TMPDIR:-/tmp}/dosekit_scaling}
mkdir -p "$work"
case="--scenario silo --width 0.04 --orifice 0.01 --stiffness 1000"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
if [ ! -f "$work/bed/bed.csv" ]; then
  echo "settling the 30,000-grain bed (native, 2 threads, once) ..."
  "$exe" dem run $case --particles 30000 --settle-t-max 0.15 --t-max 1e-4 --threads 2 \
    --out "$work/bed" --json >"$work/bed.json"
fi
run() {  # name, extra flags
  "$exe" dem run $case --init "$work/bed/bed.csv" --settle-t-max 0 --t-max 0.02 $2 \
    --out "$work/$1" --json >"$work/$1.json"
  python3 - "$work/$1" <<'PY'
import json, re, sys
d = sys.argv[1]
j = json.load(open(d + ".json"))
line = "%-10s %6d grains %6d steps  wall %6.1f s  %.3g particle-steps/s" % (
    d.rsplit("/", 1)[1], j["particles"], j["steps"], j["wall_s"], j["particle_steps_per_s"])
if j["engine"] == "liggghts":
    log = open(d + "/liggghts/liggghts.log").read()
    loops = re.findall(r"Loop time of ([0-9.e+-]+) on \d+ procs for (\d+) steps with (\d+) atoms", log)
    t = sum(float(a) for a, _, _ in loops)
    ps = sum(float(s) * float(n) for _, s, n in loops)
    mem = max(float(m) for m in re.findall(r"Memory usage per processor = ([0-9.]+) Mbytes", log))
    line += "  (loop only %.3g; %.1f MB per rank)" % (ps / t, mem)
print(line)
PY
}
run native-1 "--threads 1"
run lig-1 "--engine liggghts --ranks 1"
run native-2 "--threads 2"
run lig-2 "--engine liggghts --ranks 2"
python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
r = {k: json.load(open("%s/%s.json" % (w, k)))["particle_steps_per_s"] for k in ("native-1", "native-2", "lig-1", "lig-2")}
print("speed-up 1 -> 2: native %.3f, liggghts %.3f; native / liggghts: 1 core %.2f, 2 cores %.2f" % (
    r["native-2"] / r["native-1"], r["lig-2"] / r["lig-1"], r["native-1"] / r["lig-1"], r["native-2"] / r["lig-2"]))
PY
