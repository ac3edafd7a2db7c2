#!/bin/bash
# The reference scene side by side: gyrocomp (1 and 2 threads), LIGGGHTS and LAMMPS
# (1 and 2 MPI processes) on the same starting bed, with the peer decks of
# bench/peers/decks, the same dt (1e-7 s), warm-up (1000 steps) and timed
# step counts as bench/peers/run_timing.sh.
#
# usage: bench/run_reference.sh [NS] [REPEATS] [PEER_REPEATS] [PEER_PROCS]
#   NS            particle counts, default "1000 5000" (needs data/dense_N.data)
#   REPEATS       gyrocomp repeats, default 3
#   PEER_REPEATS  repeats of each peer run, default REPEATS
#   PEER_PROCS    MPI process counts for the peers, default "1 2"
# environment:
#   GYROCOMP_PEERS      the peers' decks and beds (default: bench/peers)
#   GYROCOMP_BUILD_DIR  CMake build folder (default: <repo>/build)
#   GYROCOMP_BENCH_BIN  a prebuilt gyrocomp-bench-scene (skips the build)
#   GYROCOMP_WORK_DIR   where to copy the data and write logs (default: mktemp)
#   GYROCOMP_THREADS    gyrocomp thread counts (default "1 2")
#
# gyrocomp runs the scene twice: with the servo plate (LIGGGHTS's scene) and
# with the fixed plate (LAMMPS's scene); each peer is compared with the
# gyrocomp run of its own scene. Rounds are interleaved (every code once per
# round) so that noise from a shared machine spreads over all of them.
# Prints a markdown table; the logs stay in the work folder.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/.." && pwd)
peers=${GYROCOMP_PEERS:-"$here/peers"}
NS=${1:-"1000 5000"}
REPS=${2:-3}
PEER_REPS=${3:-$REPS}
PROCS=${4:-"1 2"}
THREADS=${GYROCOMP_THREADS:-"1 2"}
build=${GYROCOMP_BUILD_DIR:-"$repo/build"}
bin=${GYROCOMP_BENCH_BIN:-"$build/bench/gyrocomp-bench-scene"}
python=/usr/bin/python3

die() { echo "run_reference.sh: $*" >&2; exit 1; }

if [ ! -d "$peers/decks" ] || [ ! -d "$peers/data" ]; then
  die "no peer decks/data under $peers (set GYROCOMP_PEERS)"
fi
for n in $NS; do
  if [ ! -f "$peers/data/dense_$n.data" ] || [ ! -f "$peers/data/dense_$n.plate" ]; then
    die "no bed for N = $n ($peers/data/dense_$n.data; make one with $peers/run_setup.sh $n)"
  fi
done

# --- the peers --------------------------------------------------------------
if ! command -v liggghts >/dev/null || ! command -v lmp >/dev/null || ! command -v mpirun >/dev/null; then
  sudo=""
  [ "$(id -u)" = 0 ] || sudo="sudo"
  echo "installing the peers: apt-get install -y liggghts lammps openmpi-bin" >&2
  $sudo apt-get install -y liggghts lammps openmpi-bin >&2 ||
    { $sudo apt-get update >&2 && $sudo apt-get install -y liggghts lammps openmpi-bin >&2; } ||
    die "could not install liggghts lammps openmpi-bin"
fi

# --- gyrocomp ---------------------------------------------------------------
build_note=""
if [ -z "${GYROCOMP_BENCH_BIN:-}" ]; then
  if [ ! -f "$build/CMakeCache.txt" ]; then
    cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=Release >&2 || die "cmake configure failed"
  fi
  if ! cmake --build "$build" --target gyrocomp-bench-scene -j2 >&2; then
    [ -x "$bin" ] || die "building gyrocomp-bench-scene failed"
    build_note="WARNING: building gyrocomp-bench-scene failed; using the existing $bin (built $(date -r "$bin" '+%F %T'))"
    echo "$build_note" >&2
  fi
fi
[ -x "$bin" ] || die "no gyrocomp-bench-scene at $bin"

# --- a copy of the beds and decks, so the peers' outputs stay out of the checkout
work=${GYROCOMP_WORK_DIR:-$(mktemp -d /tmp/gyrocomp-reference.XXXXXX)}
mkdir -p "$work/logs"
cp -r "$peers/data" "$peers/decks" "$work/"
chmod -R u+w "$work"
echo "work folder: $work" >&2

steps_for() {  # as run_timing.sh
  case $1 in 1000) echo 20000 ;; 5000) echo 5000 ;; *) echo 2000 ;; esac
}

failed=0
run_logged() {  # log-file command...: runs, keeps stdout+stderr in the log
  local log=$1; shift
  if ! "$@" >"$log.out" 2>&1; then
    echo "FAILED ($log.out): $*" >&2
    tail -5 "$log.out" >&2
    failed=1
    return 0
  fi
}

rounds=$(( REPS > PEER_REPS ? REPS : PEER_REPS ))
echo "# $(date -u '+%F %T UTC'); $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
echo "# NS=\"$NS\" gyrocomp threads \"$THREADS\", gyrocomp repeats $REPS, peer repeats $PEER_REPS, peer processes \"$PROCS\"; dt 1e-7 s, warm-up 1000 steps"
peer_version() {  # the banner of `$1 -h`, matched by $2
  { "$1" -h </dev/null 2>/dev/null || true; } | grep -o -m1 "$2" || true
}
echo "# gyrocomp $(git -C "$repo" describe --always --dirty 2>/dev/null || echo '(not a git checkout)'): $bin${build_note:+; $build_note}"
echo "# $(peer_version liggghts 'LIGGGHTS-PUBLIC [0-9.]*'); LAMMPS $(peer_version lmp '[0-9]* [A-Z][a-z][a-z] [0-9]* - Update [0-9]*')"
cd "$work/data"
for rep in $(seq 1 "$rounds"); do
  echo "round $rep, load average: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
  for n in $NS; do
    st=$(steps_for "$n")
    zp=$(cat "dense_$n.plate")
    if [ "$rep" -le "$REPS" ]; then
      for t in $THREADS; do
        for plate in servo fixed; do
          flag=""; [ $plate = servo ] && flag="--servo"
          echo "round $rep: gyrocomp $plate N=$n, $t thread(s)" >&2
          log="../logs/g_${plate}_N${n}_p${t}_r${rep}.log"
          if ! "$bin" --data "dense_$n.data" --plate-z "$zp" --warmup 1000 --steps "$st" \
               --repeats 1 --dt 1e-7 --threads "$t" $flag >"$log" 2>&1; then
            echo "FAILED ($log):" >&2; tail -5 "$log" >&2; failed=1
          fi
        done
      done
    fi
    if [ "$rep" -le "$PEER_REPS" ]; then
      for p in $PROCS; do
        MPI=()
        [ "$p" = 1 ] || MPI=(mpirun --allow-run-as-root --oversubscribe -np "$p")
        echo "round $rep: LIGGGHTS and LAMMPS N=$n, $p process(es)" >&2
        run_logged "../logs/t_lig_N${n}_p${p}_r${rep}.log" "${MPI[@]}" liggghts -in ../decks/lig_stiff.in \
          -var datafile "dense_$n.data" -var zplate "$zp" -var velmax 0.01 -var neq 1000 -var ntime "$st" \
          -log "../logs/t_lig_N${n}_p${p}_r${rep}.log" -echo none
        run_logged "../logs/t_lmp_N${n}_p${p}_r${rep}.log" "${MPI[@]}" lmp -in ../decks/lmp_time.in \
          -var datafile "dense_$n.data" -var zplate "$zp" -var neq 1000 -var ntime "$st" \
          -log "../logs/t_lmp_N${n}_p${p}_r${rep}.log" -echo none -nocite
      done
    fi
  done
done

"$python" "$here/reference_table.py" "$work/logs" || failed=1
echo "logs: $work/logs" >&2
[ "$failed" = 0 ] || die "some runs failed (see above)"
