#!/bin/sh
# dosekit vs LIGGGHTS on the same 12,000-grain fig8 hopper discharge, same machine, one run.
# usage: bench/peers/run_side_by_side.sh BUILD_DIR [steps=20000]
# 1. dosekit settles a 12,000-grain bed (gate shut) and writes it; 2. both codes discharge
# that bed for `steps` steps; 3. particle-steps/s are printed for 1 and 2 threads / MPI ranks.
set -eu
build=${1:?build dir}
steps=${2:-20000}
work=${WORK:-${TMPDIR:-/tmp}/dosekit_side_by_side}
mkdir -p "$work"
here=$(cd "$(dirname "$0")" && pwd)
if [ ! -f "$work/bed/bed.csv" ]; then
  # SETTLE_T_MAX caps the settling (s); default: settle until the kinetic energy is small.
  "$build/cli/dosekit" dem run --scenario fig8 --particles 12000 --t-max 1e-4 \
    --settle-t-max "${SETTLE_T_MAX:-2}" --out "$work/bed" --json >"$work/settle.json"
fi
python3 "$here/make_liggghts_inputs.py" "$work/bed/bed.csv" "$work/lig"
cp "$here/in.hopper" "$work/lig/"
"$build/bench/bench_dem_hopper" "$work/bed/bed.csv" "$steps" fig8
# Same step as dosekit's auto step; gamman = 2 beta sqrt(kn/m*) for e = 0.5, m* of two mean grains.
eval "$(python3 -c "
import math
m = 2900 * math.pi / 6 * 1e-9; k = 1e4; e = 0.5
beta = -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)
dmin = 2e-3 / 2.6; mmin = 2900 * math.pi / 6 * dmin ** 3
print('dt=%.9g gamman=%.9g' % (math.pi * math.sqrt(mmin / k) / 25, 2 * beta * math.sqrt(k / (m / 2))))")"
n=$(($(wc -l <"$work/bed/bed.csv") - 1))
for np in 1 2; do
  (cd "$work/lig" && mpirun --allow-run-as-root --oversubscribe -np $np liggghts -in in.hopper \
     -var steps "$steps" -var dt "$dt" -var gamman "$gamman" -log none >"out_$np.txt" 2>&1) || true
  loop=$(grep -m1 "Loop time of" "$work/lig/out_$np.txt" | awk '{print $4}')
  echo "LIGGGHTS fig8: $n grains, $steps steps, ranks $np: ${loop:-?} s wall, $(python3 -c "print('%.4g' % ($n * $steps / float('${loop:-nan}')))") particle-steps/s"
done
