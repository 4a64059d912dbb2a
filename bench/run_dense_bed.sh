#!/bin/sh
# A contact-heavy static load beside the hopper and the chute benchmarks (bench_dem_hopper,
# bench_dem_chute; docs/performance.md): 32,000 grains of 1 mm on a simple
# cubic lattice of pitch 1 mm (every grain touches its 6 neighbours and the walls it faces) in
# the 40 x 40 mm flat-bottomed silo, orifice shut for the whole run, gravity on, kn = kt =
# 1e4 N/m, e = 0.5, mu = 0.6, dosekit's auto step. Prints particle-steps/s on 1 and 2 threads.
# usage: bench/run_dense_bed.sh BUILD_DIR [steps=2000]
set -eu
build=${1:?usage: run_dense_bed.sh BUILD_DIR [steps]}
steps=${2:-2000}
work=${WORK:-${TMPDIR:-/tmp}/dosekit_dense_bed}
mkdir -p "$work"
# 40 x 40 columns, 20 layers; centres 0.5 mm from the side walls and the floor.
awk 'BEGIN { print "x_m,y_m,z_m,d_m";
  for (k = 0; k < 20; ++k) for (j = 0; j < 40; ++j) for (i = 0; i < 40; ++i)
    printf "%.6f,%.6f,%.6f,0.001\n", -0.0195 + 0.001 * i, -0.0195 + 0.001 * j, 0.0005 + 0.001 * k }' \
  >"$work/lattice.csv"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
"$build/bench/bench_dem_hopper" "$work/lattice.csv" "$steps" silo 1,2 width_m=0.04 \
  settle_ke_rel=1e-30 settle_t_max_s=100
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
