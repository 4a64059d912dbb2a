#!/bin/sh
# The 2-thread speed-up of the two DEM benchmarks against each core of a 2-core machine.
# usage: bench/speedup_two_cores.sh BUILD_DIR [rounds=10]
#   BUILD_DIR holds bench/bench_dem_hopper and bench/bench_dem_chute (a Release build).
#   BED=FILE    the settled hopper bed (default ${TMPDIR:-/tmp}/dosekit_side_by_side/bed/bed.csv,
#               which bench/peers/run_side_by_side.sh makes)
#   STATE=FILE  the warmed chute (default ${TMPDIR:-/tmp}/dosekit_chute/chute32k.state, which
#               bench/peers/run_chute_side_by_side.sh makes)
#   HOPPER_STEPS (default 2000), CHUTE_STEPS (default 1000)
# Each round runs a case on one thread bound to CPU 0, on one thread bound to CPU 1, then on 2
# threads; the first round is a warm-up. Per case it prints the medians (min-max) over the
# rounds of the 2-thread rate divided by CPU 0's, by CPU 1's and by the mean of the two, each
# pair of the same round. On a shared guest one core can run memory-bound work at 0.7-0.8x the
# other's speed, and which one changes within minutes (docs/performance.md, Method): a 1-thread
# reference on one core then measures the guest, while against the mean of both the ideal
# stays 2. A case whose input is missing is skipped. Needs taskset (util-linux) and python3.
set -eu
build=${1:?usage: speedup_two_cores.sh BUILD_DIR [rounds]}
rounds=${2:-10}
bed=${BED:-${TMPDIR:-/tmp}/dosekit_side_by_side/bed/bed.csv}
state=${STATE:-${TMPDIR:-/tmp}/dosekit_chute/chute32k.state}
hopper_steps=${HOPPER_STEPS:-2000}
chute_steps=${CHUTE_STEPS:-1000}
[ "$rounds" -ge 1 ] 2>/dev/null || { echo "speedup_two_cores.sh: rounds must be >= 1" >&2; exit 2; }
[ "$(nproc)" -ge 2 ] || { echo "speedup_two_cores.sh: needs 2 cores, this machine has $(nproc)" >&2; exit 2; }
for exe in "$build/bench/bench_dem_hopper" "$build/bench/bench_dem_chute"; do
  [ -x "$exe" ] || { echo "speedup_two_cores.sh: $exe not found (build targets bench_dem_hopper bench_dem_chute)" >&2; exit 2; }
done
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
rate() { sed -n 's/.* \([0-9.e+-]*\) particle-steps\/s.*/\1/p'; }

# run CASE COMMAND...: one round of CASE (the command takes the thread count last).
run() {
  name=$1
  shift
  taskset -c 0 "$@" 1 | rate >>"$out/$name.c0"
  taskset -c 1 "$@" 1 | rate >>"$out/$name.c1"
  "$@" 2 | rate >>"$out/$name.d2"
}
cases=
if [ -f "$bed" ]; then cases="$cases hopper"; else echo "hopper: no bed at $bed (bench/peers/run_side_by_side.sh makes one); skipped"; fi
if [ -f "$state" ]; then cases="$cases chute"; else echo "chute: no state at $state (bench/peers/run_chute_side_by_side.sh makes one); skipped"; fi
for name in $cases; do
  echo "$name: $rounds rounds after a warm-up ..."
  r=0
  while [ "$r" -le "$rounds" ]; do
    if [ "$name" = hopper ]; then
      run hopper "$build/bench/bench_dem_hopper" "$bed" "$hopper_steps" fig8
    else
      # (bench_dem_chute takes the thread count second: wrapped so that it comes last)
      # shellcheck disable=SC2016
      run chute sh -c 'exec "$0" "$1" "$3" 0 32000 "$2"' "$build/bench/bench_dem_chute" "$chute_steps" "$state"
    fi
    r=$((r + 1))
  done
  python3 - "$out/$name" "$name" <<'EOF'
import statistics, sys
base, name = sys.argv[1], sys.argv[2]
def rates(suffix):
    with open(base + suffix) as f:
        return [float(line) for line in f if line.strip()][1:]  # the first round warms up
c0, c1, d2 = rates(".c0"), rates(".c1"), rates(".d2")
n = min(len(c0), len(c1), len(d2))
if n == 0:
    sys.exit(f"{name}: no rates read (did the benchmark fail?)")
def show(ratios):
    return f"{statistics.median(ratios):.3f} ({min(ratios):.3f}-{max(ratios):.3f})"
print(f"{name}: {n} rounds; 1 thread on CPU 0 {statistics.median(c0[:n]):.4g}, on CPU 1 "
      f"{statistics.median(c1[:n]):.4g}, 2 threads {statistics.median(d2[:n]):.4g} particle-steps/s")
print(f"{name}: 2 threads / CPU 0 {show([d2[i] / c0[i] for i in range(n)])}, / CPU 1 "
      f"{show([d2[i] / c1[i] for i in range(n)])}, / the mean of both "
      f"{show([2 * d2[i] / (c0[i] + c1[i]) for i in range(n)])}")
EOF
done
