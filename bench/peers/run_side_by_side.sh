#!/bin/sh
# dosekit vs LIGGGHTS on the same 12,000-grain fig8 hopper discharge, same machine, one run.
# usage: bench/peers/run_side_by_side.sh BUILD_DIR [steps=5000]
#   BUILD_DIR holds cli/dosekit and bench/bench_dem_hopper (a Release build).
#   WORK=DIR keeps the settled bed between runs (default ${TMPDIR:-/tmp}/dosekit_side_by_side);
#   SETTLE_T_MAX caps the settling (s, default 2); SETTLE_THREADS (default 2).
# 1. dosekit settles a 12,000-grain bed with the gate shut and writes it (once, ~20 min on one
#    loaded core; cached in WORK).
# 2. Both codes start from that bed at rest, keep the gate shut for 200 steps, open it and
#    run to `steps` steps in all: the same grains, walls, kn = kt = 1e4 N/m, e = 0.5,
#    mu = 0.6 (grains and walls), dt (dosekit's auto step), skin 0.25 mm.
# 3. Particle-steps per second are printed for 1 and 2 threads (dosekit, OpenMP) and 1 and 2
#    MPI ranks (LIGGGHTS), interleaved so that a change of machine load hits both codes.
# LIGGGHTS is optional (`apt-get install liggghts`, not a project dependency): without it the
# dosekit figures are printed and the LIGGGHTS ones are skipped (exit 0).
set -eu
build=${1:?usage: run_side_by_side.sh BUILD_DIR [steps]}
steps=${2:-5000}
shut=200  # = dosekit's first settle check (kSettleCheckEvery in ground_dem/src/case/run.cpp)
work=${WORK:-${TMPDIR:-/tmp}/dosekit_side_by_side}
here=$(cd "$(dirname "$0")" && pwd)
for exe in "$build/cli/dosekit" "$build/bench/bench_dem_hopper"; do
  [ -x "$exe" ] || { echo "run_side_by_side.sh: $exe not found (build targets dosekit bench_dem_hopper)" >&2; exit 2; }
done
[ "$steps" -gt "$shut" ] || { echo "run_side_by_side.sh: steps must be > $shut" >&2; exit 2; }
mkdir -p "$work"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
if [ ! -f "$work/bed/bed.csv" ]; then
  echo "settling a 12,000-grain fig8 bed (once, kept in $work/bed) ..."
  "$build/cli/dosekit" dem run --scenario fig8 --particles 12000 --t-max 1e-4 \
    --settle-t-max "${SETTLE_T_MAX:-2}" --threads "${SETTLE_THREADS:-2}" \
    --out "$work/bed" --json >"$work/settle.json"
fi
n=$(($(wc -l <"$work/bed/bed.csv") - 1))

have_lig=yes
if ! command -v liggghts >/dev/null 2>&1 || ! command -v mpirun >/dev/null 2>&1; then
  have_lig=no
  echo "LIGGGHTS: not installed (apt-get install liggghts); LIGGGHTS runs skipped"
else
  python3 "$here/make_liggghts_inputs.py" "$work/bed/bed.csv" "$work/lig" >/dev/null
  cp "$here/in.hopper" "$work/lig/"
  # gamman (1/s): LIGGGHTS multiplies it by m*, so gamman m* = 2 beta sqrt(kn m*) for two mean
  # grains (m* = m/2), beta from e = 0.5 as in dosekit.
  gamman=$(python3 -c "
import math
m = 2900 * math.pi / 6 * 1e-9; k = 1e4; e = 0.5
beta = -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)
print('%.9g' % (2 * beta * math.sqrt(k / (m / 2))))")
fi

dt=
for t in 1 2; do
  line=$("$build/bench/bench_dem_hopper" "$work/bed/bed.csv" "$steps" fig8 "$t")
  echo "$line  [load $(cut -d' ' -f1 /proc/loadavg)]"
  eval "d$t=$(echo "$line" | sed -n 's/.* \([0-9.e+-]*\) particle-steps\/s.*/\1/p')"
  # LIGGGHTS gets exactly dosekit's step.
  dt=$(echo "$line" | sed -n 's/.* dt \([0-9.e+-]*\) s.*/\1/p')
  [ "$have_lig" = yes ] || continue
  out="$work/lig/out_$t.txt"
  if (cd "$work/lig" && mpirun --allow-run-as-root --oversubscribe -np "$t" liggghts -in in.hopper \
        -var steps "$steps" -var shut "$shut" -var dt "$dt" -var gamman "$gamman" -log none) >"$out" 2>&1; then
    loop=$(awk '/^Loop time of/ {s += $4} END {if (NR) printf "%.6g", s}' "$out")
    loops=$(grep -c '^Loop time of' "$out" || true)
  else
    loops=0
  fi
  if [ "$loops" != 2 ]; then
    echo "LIGGGHTS fig8: ranks $t: run failed, see $out"; tail -5 "$out"; continue
  fi
  eval "l$t=$(python3 -c "print('%.4g' % ($n * $steps / $loop))")"
  echo "LIGGGHTS fig8: $n grains, $steps steps, dt $dt s, ranks $t: $loop s wall, $(eval echo \$l$t) particle-steps/s  [load $(cut -d' ' -f1 /proc/loadavg)]"
done
python3 "$here/summary.py" "${d1:-}" "${d2:-}" "${l1:-}" "${l2:-}"
