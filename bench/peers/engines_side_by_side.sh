#!/bin/sh
# Both dosekit engines on the same case from the same settled bed: `dem run --engine native`
# and `--engine liggghts` (LIGGGHTS 3.8 under mpirun), at 1, 0.38 and 0.16 g0, for fig8 and
# silo; prints each run's rates and the LIGGGHTS / native ratio (compare_engines.py).
# usage: bench/peers/engines_side_by_side.sh BUILD_DIR [fig8|silo|silo-deep|fig8-head ...]
#   WORK=DIR keeps beds and runs (default ${TMPDIR:-/tmp}/dosekit_engines); a bed is settled
#   once (native engine, 1 g0, gate shut) and reused. RANKS (default 1) for LIGGGHTS, THREADS
#   (default 1) for the native engine.
# The cases (docs/validation.md, "Native and LIGGGHTS engines"): kn = kt = 1e3 N/m (linear),
# e = 0.5, mu = 0.6, 1 mm grains (sd 10 %, max/min 1.6);
#   fig8: the default hopper, 4,000 grains (the bed stays in the two stages), run until empty;
#   silo: 20 mm box, 7 mm outlet, 6,000 grains (~15 mm deep), run for 0.35 s sqrt(g0/g), i.e.
#         the same share of the bed at every g;
#   silo-deep: the same silo with 12,000 grains (~30 mm deep), run for 0.75 s sqrt(g0/g), while
#         the bed stays more than 2 D deep: each engine's steady window is compared;
#   fig8-head: the default hopper under a constant head of 20 mm = 2 D (--head 0.02, the fill
#         the head needs), run for 0.5 s sqrt(g0/g) to the end (--steady-ci 0): each engine's
#         steady window is compared.
set -eu
build=${1:?usage: engines_side_by_side.sh BUILD_DIR [fig8|silo ...]}
shift
[ $# -gt 0 ] || set -- fig8 silo
exe=$build/cli/dosekit
[ -x "$exe" ] || { echo "engines_side_by_side.sh: $exe not found" >&2; exit 2; }
command -v liggghts >/dev/null 2>&1 || { echo "LIGGGHTS: not installed (apt-get install liggghts)" >&2; exit 2; }
work=${WORK:-${TMPDIR:-/tmp}/dosekit_engines}
here=$(cd "$(dirname "$0")" && pwd)
ranks=${RANKS:-1}
mkdir -p "$work"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
law="--stiffness 1000 --restitution 0.5 --friction 0.6 --wall-friction 0.6"
for sc in "$@"; do
  case $sc in
    fig8) geo="--scenario fig8 --particles 4000" ;;
    silo) geo="--scenario silo --width 0.02 --orifice 0.007 --particles 6000" ;;
    silo-deep) geo="--scenario silo --width 0.02 --orifice 0.007 --particles 12000" ;;
    fig8-head) geo="--scenario fig8 --head 0.02 --particles 0 --steady-ci 0" ;;
    *) echo "engines_side_by_side.sh: unknown scenario $sc" >&2; exit 2 ;;
  esac
  if [ ! -f "$work/$sc-bed/bed.csv" ]; then
    echo "settling the $sc bed (native, 1 g0, once) ..."
    "$exe" dem run $geo $law --settle-t-max 0.4 --t-max 1e-4 --threads "${THREADS:-1}" \
      --out "$work/$sc-bed" --json >"$work/$sc-bed.json"
  fi
  for gr in 1 0.38 0.16; do
    g=$(python3 -c "print(repr($gr * 9.80665))")
    case $sc in
      fig8) tmax=3 ;;
      silo) tmax=$(python3 -c "print(repr(0.35 / $gr ** 0.5))") ;;
      silo-deep) tmax=$(python3 -c "print(repr(0.75 / $gr ** 0.5))") ;;
      fig8-head) tmax=$(python3 -c "print(repr(0.5 / $gr ** 0.5))") ;;
    esac
    for eng in native liggghts; do
      out="$work/$sc-$gr-$eng"
      extra="--threads ${THREADS:-1}"
      [ "$eng" = liggghts ] && extra="--engine liggghts --ranks $ranks"
      "$exe" dem run $geo $law --init "$work/$sc-bed/bed.csv" --g "$g" --t-max "$tmax" \
        --settle-t-max 0.05 $extra --out "$out" --json >"$out.json"
      echo "$sc g=$gr g0 $eng: $(python3 -c "import json; j=json.load(open('$out.json')); print('wall %.0f s, %s, discharged %.4g kg' % (j['wall_s'], j['stop_reason'], j['mass_discharged_kg']))")"
    done
  done
done
python3 "$here/compare_engines.py" "$work" "$@"
