#!/bin/bash
# The speed targets of issue 6 that need gyrocomp alone, each a ratio of two
# runs of gyrocomp-bench-scene made back to back in the same round (rounds
# interleave every case, so a busy machine slows all of them alike):
#   gyrating    mold gyrating (0.25 deg, 30 rpm) + servo plate vs static servo plate
#   lubrication 100 cP lubrication vs dry
#   threads     2 threads vs 1, dry and at 100 cP (with each member's waits per step)
#               and, at the end, the time a cache line takes between the cores
#   scaling     ns per particle-step and peak memory for N = 1000 ... 100000
#               (N = 20000: its own bed if bench/peers/run_setup.sh made
#               it, else the 5000 bed stacked 4 times; N = 100000: the 20000 bed
#               stacked 5 times, or the 5000 bed 20 times; see --stack). A
#               stacked bed loses contacts while its copies settle on each
#               other: compare contacts / particle before reading a ratio.
#   skips       what a dry or frictionless scene skips, shown by not skipping it:
#               a vanishing viscosity (1e-9 Pa s) runs the lubrication pass and
#               its long list; a vanishing friction (1e-9) runs the tangential
#               springs and rotation that friction 0 skips
# usage: bench/run_targets.sh [ROUNDS] [STEPS]   (defaults 3 and 2000)
# environment: GYROCOMP_PEERS, GYROCOMP_BUILD_DIR, GYROCOMP_BENCH_BIN as run_reference.sh
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/.." && pwd)
data="${GYROCOMP_PEERS:-"$here/peers"}/data"
build=${GYROCOMP_BUILD_DIR:-"$repo/build"}
bin=${GYROCOMP_BENCH_BIN:-"$build/bench/gyrocomp-bench-scene"}
ROUNDS=${1:-3}
STEPS=${2:-2000}
[ -n "${GYROCOMP_BENCH_BIN:-}" ] ||
  cmake --build "$build" --target gyrocomp-bench-scene gyrocomp-core-latency -j2 >&2
latency=${GYROCOMP_LATENCY_BIN:-"$build/bench/gyrocomp-core-latency"}
[ -f "$data/dense_5000.data" ] || { echo "run_targets.sh: no $data/dense_5000.data" >&2; exit 1; }

z1000=$(cat "$data/dense_1000.plate")
z5000=$(cat "$data/dense_5000.plate")
bed5000=(--data "$data/dense_5000.data" --plate-z "$z5000")
if [ -f "$data/dense_20000.data" ]; then
  bed20000=(--data "$data/dense_20000.data" --plate-z "$(cat "$data/dense_20000.plate")")
  bed100000=("${bed20000[@]}" --stack 5)
else
  bed20000=("${bed5000[@]}" --stack 4)
  bed100000=("${bed5000[@]}" --stack 20)
fi
# name|arguments
cases=(
  "static_servo|${bed5000[*]} --servo"
  "gyrating|${bed5000[*]} --gyrate"
  "dry|${bed5000[*]}"
  "lubrication_100cP|${bed5000[*]} --viscosity 0.1"
  "lubrication_100cP_threads_2|${bed5000[*]} --viscosity 0.1 --threads 2"
  "threads_1|${bed5000[*]} --threads 1"
  "threads_2|${bed5000[*]} --threads 2"
  "lubrication_pass_on_dry|${bed5000[*]} --viscosity 1e-9"
  "frictionless|${bed5000[*]} --friction 0"
  "friction_1e-9|${bed5000[*]} --friction 1e-9"
  "N1000|--data $data/dense_1000.data --plate-z $z1000"
  "N5000|${bed5000[*]}"
  "N20000|${bed20000[*]}"
  "N100000|${bed100000[*]}"
)
out=$(mktemp -d /tmp/gyrocomp-targets.XXXXXX)
echo "# $(date -u '+%F %T UTC'); $(nproc) cores; gyrocomp $(git -C "$repo" describe --always --dirty); $STEPS timed steps, $ROUNDS rounds; logs in $out"
before=$([ -x "$latency" ] && "$latency" | cut -d' ' -f1-2 || echo "not measured")
for r in $(seq 1 "$ROUNDS"); do
  for c in "${cases[@]}"; do
    name=${c%%|*}; args=${c#*|}
    steps=$STEPS
    case $name in N100000) steps=$(( STEPS / 4 > 100 ? STEPS / 4 : 100 )) ;; esac
    echo "round $r: $name (load $(cut -d' ' -f1 /proc/loadavg))" >&2
    # shellcheck disable=SC2086
    "$bin" $args --warmup 500 --steps "$steps" --repeats 1 >"$out/${name}_r$r.log" 2>&1 ||
      { echo "FAILED: $name (see $out/${name}_r$r.log)" >&2; tail -3 "$out/${name}_r$r.log" >&2; }
  done
done
/usr/bin/python3 "$here/targets_table.py" "$out"
# The cores' distance, which the two-thread ratios depend on, before and after.
if [ -x "$latency" ]; then
  echo "# cores: before the rounds $before; after them $("$latency" | cut -d' ' -f1-2)"
fi
