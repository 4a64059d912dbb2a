#!/bin/sh
# dosekit vs LIGGGHTS on dosekit's set-up of the LAMMPS `chute` benchmark (32,000 grains on a
# frozen rough base, periodic in x and y, gravity tilted 26 deg), same state, same machine.
# usage: bench/peers/run_chute_side_by_side.sh BUILD_DIR [steps=1000]
#   BUILD_DIR holds bench/bench_dem_chute (a Release build).
#   WORK=DIR keeps the warmed state between runs (default ${TMPDIR:-/tmp}/dosekit_chute).
# 1. dosekit builds the chute and runs 40,000 warm-up steps once (~6 min on 2 idle cores,
#    WARM_THREADS=2 by default), keeping the state in WORK/chute32k.state (+ .csv for peers).
# 2. Both codes run `steps` steps from that state: dosekit on 1 and 2 OpenMP threads,
#    LIGGGHTS (bench/peers/in.chute) on 1 and 2 MPI ranks, interleaved so that a change of
#    machine load hits both. Particle-steps/s = 32,000 x steps / the stepping time.
# LIGGGHTS is optional (`apt-get install liggghts`): without it only dosekit's figures print.
set -eu
build=${1:?usage: run_chute_side_by_side.sh BUILD_DIR [steps]}
steps=${2:-1000}
work=${WORK:-${TMPDIR:-/tmp}/dosekit_chute}
here=$(cd "$(dirname "$0")" && pwd)
exe="$build/bench/bench_dem_chute"
[ -x "$exe" ] || { echo "run_chute_side_by_side.sh: $exe not found (build target bench_dem_chute)" >&2; exit 2; }
mkdir -p "$work"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
state="$work/chute32k.state"
if [ ! -f "$state" ] || [ ! -f "$state.csv" ]; then
  rm -f "$state" "$state.csv"
  echo "warming up the chute (once, kept in $work) ..."
  "$exe" 1 "${WARM_THREADS:-2}" 40000 32000 "$state" "$state.csv"
fi

have_lig=yes
if ! command -v liggghts >/dev/null 2>&1 || ! command -v mpirun >/dev/null 2>&1; then
  have_lig=no
  echo "LIGGGHTS: not installed (apt-get install liggghts); LIGGGHTS runs skipped"
else
  python3 "$here/make_liggghts_chute.py" "$state.csv" "$work/lig" >/dev/null
  cp "$here/in.chute" "$work/lig/"
fi
n=$(($(wc -l <"$state.csv") - 1))
for t in 1 2; do
  line=$("$exe" "$steps" "$t" 0 32000 "$state" | tail -1)
  echo "$line  [load $(cut -d' ' -f1 /proc/loadavg)]"
  eval "d$t=$(echo "$line" | sed -n 's/.* \([0-9.e+-]*\) particle-steps\/s.*/\1/p')"
  [ "$have_lig" = yes ] || continue
  out="$work/lig/out_$t.txt"
  if (cd "$work/lig" && mpirun --allow-run-as-root --oversubscribe -np "$t" liggghts -in in.chute \
        -var steps "$steps" -log none) >"$out" 2>&1; then
    loop=$(awk '/^Loop time of/ {print $4}' "$out" | tail -1)
  else
    loop=
  fi
  if [ -z "$loop" ]; then
    echo "LIGGGHTS chute: ranks $t: run failed, see $out"; tail -5 "$out"; continue
  fi
  eval "l$t=$(python3 -c "print('%.4g' % ($n * $steps / $loop))")"
  echo "LIGGGHTS chute: $n grains, $steps steps, ranks $t: $loop s wall, $(eval echo \$l$t) particle-steps/s  [load $(cut -d' ' -f1 /proc/loadavg)]"
done
python3 "$here/summary.py" "${d1:-}" "${d2:-}" "${l1:-}" "${l2:-}"
