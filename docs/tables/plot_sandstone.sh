#!/usr/bin/env bash
# Plots a `dosekit dem sweep` table (mass flow rate vs g, 95 % intervals) against Kirya (eq 18,
# Q·L for the square outlet) and Beverloo (square form, C = 0.58, k = 1.5) from the dosekit
# CLI, plus the Beverloo law fitted to the table. Used for docs/tables.md.
#   docs/tables/plot_sandstone.sh DOSEKIT TABLE.csv TABLE.json OUT.png
set -euo pipefail
dosekit="$1" table="$2" sidecar="$3" png="$4"
dir="$(dirname "$png")"
models="$dir/sandstone_models.csv"

# Models on a g grid, from the same CLI a user runs (Table 1 sandstone, 1 mm grains,
# 10 mm square outlet).
echo "g_m_s2,kirya_kg_s,beverloo_kg_s" > "$models"
for g in 0.5 1 1.62 2.5 3.71 5 7.5 9.81 12.5 15 19.62; do
  k=$("$dosekit" kirya --g "$g" --mu 0.6 --a 0.01 --d 0.001 --length 0.01 --density 2900 \
      --porosity 0.36 --json | python3 -c 'import json,sys; print(repr(json.load(sys.stdin)["mass_rate_kg_s"]))')
  b=$("$dosekit" beverloo --g "$g" --D 0.01 --d 0.001 --C 0.58 --k 1.5 --shape square \
      --density 2900 --porosity 0.36 --json | python3 -c 'import json,sys; print(repr(json.load(sys.stdin)["mass_rate_kg_s"]))')
  echo "$g,$k,$b" >> "$models"
done

# The fitted law W = C·(4/π)·ρ_b·g^n·(D − k d)^{5/2} (square; circle without 4/π) with the
# sweep's C and n.
read -r cfree n rho D d kk shape < <(python3 -c '
import json,math,sys
f=json.load(open(sys.argv[1]))["fit"]
assert f["form"] in ("square", "circle"), "slot tables need the slot form"
print(f["c_free"], f["g_exponent"], f["bulk_density_kg_m3"], f["orifice_m"], f["grain_diameter_m"], f["k"],
      4/math.pi if f["form"] == "square" else 1.0)' "$sidecar")

cat > "$png.gp" <<EOF
set terminal pngcairo size 900,600 font ",11"
set output '$png'
set datafile separator ','
set key top left
set grid
set xlabel 'g (m/s^2)'
set ylabel 'mass flow rate (kg/s)'
set title 'Sandstone simulant, Fig. 8 hopper, 10 mm square outlet (DEM: coarse-grained, see docs/tables.md)'
fit_w(x) = $cfree*$shape*$rho*x**$n*($D-$kk*$d)**2.5
plot '$models' every ::1 using 1:2 with lines lw 2 title 'Kirya eq 18 (Q L, mu = 0.6)', \\
     '$models' every ::1 using 1:3 with lines lw 2 dt 2 title 'Beverloo square, C = 0.58, k = 1.5', \\
     [0.5:19.62] fit_w(x) with lines lw 1 dt 3 lc rgb 'black' title sprintf('Beverloo fitted to DEM: C = %.3f, n = %.3f', $cfree, $n), \\
     '$table' every ::1 using 1:2:3 with yerrorbars pt 7 ps 1.2 lc rgb 'red' title 'DEM sweep (mean, 95 % CI over seeds)'
EOF
gnuplot "$png.gp"
