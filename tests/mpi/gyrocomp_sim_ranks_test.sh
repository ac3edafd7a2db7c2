#!/bin/sh
# gyrocomp-sim under mpirun: with one rank exactly as a plain run; with two,
# one job split over both, whose curve is one rank's to the last digit and
# whose result, CSV and lines rank 0 alone writes (none twice), and every
# error's exit code on all ranks; with "threads": 2 per rank, one rank's
# two-thread result.
# Usage: gyrocomp_sim_ranks_test.sh SIM EXAMPLES_DIR MPIRUN [MPIRUN_FLAGS...]
set -u
sim=$1 examples=$2
shift 2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
# expect NAME WANT GOT
expect() { [ "$2" = "$3" ] || fail "$1: expected $2, got $3"; }
count() { grep -c -- "$1" "$2"; }
# A result but for the clock.
timeless() { grep -v -e wall_seconds -e ns_per_particle_step "$1"; }

# A gyratory job of a second: 100 spheres, 10 ms of gyration.
cat > tiny.json <<'SPEC'
{"gyratory": {"mean_diameter_mm": 2, "particle_count": 100, "mold_diameter_mm": 16,
  "material": {"name": "stone", "youngs_modulus": 30e9, "poisson_ratio": 0.2, "density": 2650,
               "friction": 0.2, "restitution": 0.5},
  "tilt_deg": 0.25, "speed_rpm": 100, "pressure_kpa": 10, "viscosity_cp": 0,
  "stiffness_scale": 0.005, "seed": 1, "duration": 0.01, "settle_energy_ratio": 1e-3,
  "settle_max_time": 0.1, "load_time": 0.01, "sample_interval": 0.002}}
SPEC

"$sim" --spec tiny.json --out plain.json --curve-csv plain.csv 2> plain.err
expect "plain run: exit code" 0 $?

"$@" -np 1 "$sim" --spec tiny.json --out one.json --curve-csv one.csv 2> one.err
expect "1 rank: exit code" 0 $?
cmp -s plain.csv one.csv || fail "1 rank: the curve differs from the plain run's"
# The same lines but for wall times, and the progress lines the wall clock paces.
steady() { grep -v -e ': clock [^,]* s$' -e '% done$' "$1" | sed 's/[0-9.]* s wall/- s wall/'; }
[ "$(steady plain.err)" = "$(steady one.err)" ] || fail "1 rank: stderr differs from the plain run's"

"$@" -np 2 "$sim" --spec tiny.json --out - --curve-csv two.csv > two.out 2> two.err
expect "2 ranks: exit code" 0 $?
expect "2 ranks: results on stdout" 1 "$(count '^ "status": "SUCCEEDED"' two.out)"
expect "2 ranks: header lines" 1 "$(count '^gyratory compaction:' two.err)"
expect "2 ranks: summary lines" 1 "$(count '^stopped: duration' two.err)"
expect "2 ranks: curve rows" "$(wc -l < plain.csv)" "$(wc -l < two.csv 2>/dev/null)"
# The split gives one rank's numbers, to the last digit.
cmp -s plain.csv two.csv || fail "2 ranks: the curve differs from one rank's"
[ -z "$(find . -name '*.tmp')" ] || fail "2 ranks: temporary files left"

# With "threads": 2 each rank runs two threads, and the curve is that of
# one rank with two (this run is too small for the team to run, which the
# engine's tests check: here the setting reaches the ranks and is accepted).
sed 's/"sample_interval": 0.002/"sample_interval": 0.002, "threads": 2/' tiny.json > threads.json
grep -q '"threads": 2' threads.json || fail "threads.json: the spec has no threads"
"$sim" --spec threads.json --out threads_one.json --curve-csv threads_one.csv 2> threads_one.err
expect "2 threads, plain run: exit code" 0 $?
"$@" -np 2 "$sim" --spec threads.json --out threads_two.json --curve-csv threads_two.csv 2> threads_two.err
expect "2 ranks of 2 threads: exit code" 0 $?
cmp -s threads_one.csv threads_two.csv || fail "2 ranks of 2 threads: the curve differs from one rank's"

# A free scene big enough for the team (a lattice of 6750 touching spheres,
# some 20,000 list entries, falling onto a floor): two threads sum as one
# does not, and two ranks of two threads give one rank's two-thread result.
awk 'BEGIN {
  r = 1e-3; s = 1.99e-3; n = 0
  printf "{\"free_scene\": {\"materials\": [{\"name\": \"stone\", \"youngs_modulus\": 1e8,"
  printf " \"poisson_ratio\": 0.2, \"density\": 2650, \"friction\": 0.4, \"restitution\": 0.5}],"
  printf " \"particles\": ["
  for (k = 0; k < 30; k++) for (j = 0; j < 15; j++) for (i = 0; i < 15; i++) {
    q = (i * 7 + j * 13 + k * 29) % 17
    printf "%s{\"radius\": %.6e, \"position\": {\"x\": %.6e, \"y\": %.6e, \"z\": %.6e},", \
      (n++ ? "," : ""), r * (0.98 + 0.04 * q / 17), (i + 0.5) * s, (j + 0.5) * s, (k + 0.5) * s
    printf " \"velocity\": {\"x\": %.3e, \"y\": %.3e, \"z\": -0.1}}", 0.003 * (q - 8), 0.002 * (8 - q)
  }
  printf "], \"planes\": [{\"point\": {\"x\": 0, \"y\": 0, \"z\": 0}, \"normal\": {\"x\": 0, \"y\": 0, \"z\": 1}}],"
  printf " \"gravity\": {\"x\": 0, \"y\": 0, \"z\": -9.81}, \"duration\": 2e-4, \"threads\": THREADS,"
  printf " \"output\": {\"final_state\": true}}}\n"
}' > lattice.awk.json
sed 's/THREADS/1/' lattice.awk.json > lattice1.json
sed 's/THREADS/2/' lattice.awk.json > lattice2.json
"$sim" --spec lattice1.json --out lattice_1x1.json 2> lattice_1x1.err
expect "lattice, 1 thread: exit code" 0 $?
"$sim" --spec lattice2.json --out lattice_1x2.json 2> lattice_1x2.err
expect "lattice, 2 threads: exit code" 0 $?
"$@" -np 2 "$sim" --spec lattice2.json --out lattice_2x2.json 2> lattice_2x2.err
expect "lattice, 2 ranks of 2 threads: exit code" 0 $?
[ "$(timeless lattice_1x1.json)" != "$(timeless lattice_1x2.json)" ] ||
  fail "lattice: two threads give one thread's result (the team did not run)"
[ "$(timeless lattice_1x2.json)" = "$(timeless lattice_2x2.json)" ] ||
  fail "lattice: 2 ranks of 2 threads differ from 1 rank of 2"

# Rank 0 alone fails (it writes); the others exit with its code too.
"$@" -np 2 "$sim" --spec tiny.json --out no_such_dir/result.json 2> unwritable.err
expect "2 ranks, unwritable result: exit code" 1 $?
expect "2 ranks, unwritable result: messages" 1 "$(count 'cannot write the result' unwritable.err)"

# A free scene split over two ranks: one rank's result but for the clock.
"$sim" --spec "$examples/two_spheres.json" --out free_one.json 2> free_one.err
"$@" -np 2 "$sim" --spec "$examples/two_spheres.json" --out free.json 2> free.err
expect "2 ranks, free scene: exit code" 0 $?
[ "$(timeless free_one.json)" = "$(timeless free.json)" ] || fail "2 ranks, free scene: the result differs from one rank's"

echo '{"free_scene": {"duration": -1}}' > invalid.json
"$@" -np 2 "$sim" --spec invalid.json --out invalid_result.json 2> invalid.err
expect "2 ranks, invalid spec: exit code" 2 $?
expect "2 ranks, invalid spec: messages" 1 "$(count 'invalid spec' invalid.err)"

"$@" -np 2 "$sim" --spec missing.json 2> missing.err
expect "2 ranks, missing spec: exit code" 1 $?
expect "2 ranks, missing spec: messages" 1 "$(count 'no such file' missing.err)"

if [ "$failures" -ne 0 ]; then
  for f in one.err two.err threads_one.err threads_two.err lattice_2x2.err unwritable.err free.err invalid.err missing.err; do echo "--- $f"; cat "$f"; done
  exit 1
fi
echo "gyrocomp-sim under mpirun: all checks passed"
