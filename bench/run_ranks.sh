#!/bin/bash
# Ranks against threads against the peers' processes (issue 23): the reference
# scene of bench/peers at N = 5000 and 20,000, in interleaved rounds of
#   LAMMPS 1 process, LAMMPS 2 processes, LIGGGHTS 1 and 2 processes (dry:
#     the peers have no lubrication),
#   gyrocomp 1 thread, 2 threads (--threads 2), 1 rank and 2 ranks
#     (mpirun -np 1|2 gyrocomp-bench-scene), dry and wet (--viscosity 0.1),
#     on the servo plate (LIGGGHTS's scene) and the fixed plate (LAMMPS's),
# with the same dt (1e-7 s), warm-up (1000 steps) and timed steps as
# bench/run_reference.sh (5000 steps at N = 5000, 2000 at N = 20,000).
# First a ping-pong (bench/mpi_pingpong.cc, built with mpicxx) measures the
# MPI latency and bandwidth for bench/scaling_model.py.
#
# gyrocomp's rank cells need the binary's MPI mode: a probe (2 steps of the
# smallest bed under mpirun) must print exactly one `repeat` line with a
# `ranks=P` token. A binary without it (or one that fails, hangs past
# RUN_TIMEOUT or prints no such line) gets "n/a" in those cells; the rest of
# the run goes on. The table reads `ghost_fraction=` and `comm_us_per_step=`
# from the repeat line where the MPI mode prints them.
#
# usage: bench/run_ranks.sh [REPEATS] [NS] [STEPS]
#   REPEATS  rounds, default 3 (on 2 quiet cores about 2.2 minutes a round
#            while the rank cells are n/a, about 3.2 with them: estimated from
#            the cells' ns per particle-step and a smoke run's start-up costs)
#   NS       particle counts, default "5000 20000" (needs data/dense_N.data)
#   STEPS    timed steps for every N (default: 5000 at N <= 5000, 2000 above);
#            a small number (with GYROCOMP_WARMUP=100) is a smoke test
# environment:
#   MPIRUN_FLAGS        mpirun's flags (default: --allow-run-as-root
#                       --oversubscribe --mca btl self,vader; binds one
#                       process a core, Open MPI's default at 2 processes)
#   GYROCOMP_PEERS      the peers' decks and beds (default: bench/peers)
#   GYROCOMP_BUILD_DIR  CMake build folder (default: <repo>/build)
#   GYROCOMP_BENCH_BIN  a prebuilt gyrocomp-bench-scene (skips the build)
#   GYROCOMP_WORK_DIR   where to copy the data and write logs (default: mktemp)
#   GYROCOMP_WARMUP     untimed steps (default 1000)
#   GYROCOMP_VISCOSITY  the wet runs' viscosity, Pa s (default 0.1)
#   GYROCOMP_FLUIDS     "dry wet" (default), or one of them
#   GYROCOMP_PLATES     "servo fixed" (default), or one of them
#   GYROCOMP_MODES      gyrocomp's cells, default "t1 t2 r1 r2"
#                       (threads 1, 2; ranks 1, 2)
#   PEER_PROCS          the peers' process counts (default "1 2"; "" skips them)
#   PEER_GRID           the peers' process grid at 2 processes, e.g. "1 1 2"
#                       (z slabs as gyrocomp's); default: their own choice
#   RUN_TIMEOUT         seconds before one run is killed (default 900)
# Prints the tables of bench/ranks_table.py, writes ranks.json beside the logs
# (the measured figures) and ends with `bench/scaling_model.py check` on them.
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/.." && pwd)
peers=${GYROCOMP_PEERS:-"$here/peers"}
REPS=${1:-3}
NS=${2:-"5000 20000"}
STEPS=${3:-}
WARMUP=${GYROCOMP_WARMUP:-1000}
VISC=${GYROCOMP_VISCOSITY:-0.1}
FLUIDS=${GYROCOMP_FLUIDS:-"dry wet"}
PLATES=${GYROCOMP_PLATES:-"servo fixed"}
MODES=${GYROCOMP_MODES:-"t1 t2 r1 r2"}
PROCS=${PEER_PROCS-"1 2"}
GRID=${PEER_GRID:-}
TIMEOUT=${RUN_TIMEOUT:-900}
# One place for mpirun's flags: root in a container needs --allow-run-as-root;
# --oversubscribe lets 2 processes run where Open MPI counts fewer slots;
# btl self,vader keeps it to shared memory (no probing of TCP or InfiniBand).
MPIRUN_FLAGS=${MPIRUN_FLAGS:-"--allow-run-as-root --oversubscribe --mca btl self,vader"}
build=${GYROCOMP_BUILD_DIR:-"$repo/build"}
bin=${GYROCOMP_BENCH_BIN:-"$build/bench/gyrocomp-bench-scene"}
python=/usr/bin/python3

die() { echo "run_ranks.sh: $*" >&2; exit 1; }
read -r -a MPI_FLAGS <<<"$MPIRUN_FLAGS"

[ -d "$peers/decks" ] && [ -d "$peers/data" ] || die "no peer decks/data under $peers (set GYROCOMP_PEERS)"
for n in $NS; do
  [ -f "$peers/data/dense_$n.data" ] && [ -f "$peers/data/dense_$n.plate" ] ||
    die "no bed for N = $n ($peers/data/dense_$n.data; make one with $peers/run_setup.sh $n)"
done
for tool in mpirun mpicxx; do command -v $tool >/dev/null || die "no $tool (apt-get install openmpi-bin libopenmpi-dev)"; done
if [ -n "$PROCS" ]; then
  for tool in lmp liggghts; do command -v $tool >/dev/null || die "no $tool (apt-get install lammps liggghts)"; done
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

# --- a copy of the beds and decks: the peers' outputs stay out of the checkout
work=${GYROCOMP_WORK_DIR:-$(mktemp -d /tmp/gyrocomp-ranks.XXXXXX)}
mkdir -p "$work/logs" "$work/data"
cp -r "$peers/decks" "$work/"
cp "$peers"/data/plate.stl "$work/data/"
for n in $NS; do cp "$peers/data/dense_$n.data" "$peers/data/dense_$n.plate" "$work/data/"; done
chmod -R u+w "$work"
logs="$work/logs"
echo "work folder: $work" >&2

steps_for() {
  if [ -n "$STEPS" ]; then echo "$STEPS"; elif [ "$1" -le 5000 ]; then echo 5000; else echo 2000; fi
}

failed=0
note_failure() {  # log rc command...
  local log=$1 rc=$2; shift 2
  echo "# run_ranks: FAILED rc=$rc: $*" >>"$log"
  echo "FAILED (rc $rc, $log): $*" >&2
  tail -4 "$log" >&2
}

# --- the MPI figures for the scaling model ------------------------------------
mpicxx -O2 -o "$work/mpi_pingpong" "$here/mpi_pingpong.cc" || die "mpicxx could not build mpi_pingpong"
if ! timeout 300 mpirun "${MPI_FLAGS[@]}" -np 2 "$work/mpi_pingpong" >"$logs/pingpong.log" 2>&1; then
  echo "ping-pong failed (see $logs/pingpong.log); MPIRUN_FLAGS=\"$MPIRUN_FLAGS\"" >&2
  failed=1
fi

# --- does the binary have an MPI mode? ------------------------------------------
probe_n=$(for n in $NS; do echo "$n"; done | sort -n | head -1)
probe_zp=$(cat "$work/data/dense_$probe_n.plate")
declare -A rank_ok=()
for np in 1 2; do
  case " $MODES " in *" r$np "*) ;; *) continue ;; esac
  log="$logs/probe_r$np.log"
  if ! (cd "$work/data" && timeout 300 mpirun "${MPI_FLAGS[@]}" -np "$np" "$bin" --data "dense_$probe_n.data" \
        --plate-z "$probe_zp" --warmup 0 --steps 2 --repeats 1 --dt 1e-7) >"$log" 2>&1; then
    rank_ok[$np]="the probe failed (probe_r$np.log)"
  elif [ "$(grep -c '^repeat ' "$log")" != 1 ] || ! grep '^repeat ' "$log" | grep -q " ranks=$np\b"; then
    rank_ok[$np]="no MPI mode in this binary (no single repeat line with ranks=$np)"
  else
    rank_ok[$np]=ok
  fi
  echo "gyrocomp on $np rank(s): ${rank_ok[$np]}" >&2
done

# --- header -------------------------------------------------------------------
peer_version() {  # the banner of `$1 -h`, matched by $2
  { "$1" -h </dev/null 2>/dev/null || true; } | grep -o -m1 "$2" || true
}
{
  echo "# $(date -u '+%F %T UTC'); $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
  echo "# NS=\"$NS\" rounds $REPS, steps ${STEPS:-5000 at N <= 5000, 2000 above}, warm-up $WARMUP, dt 1e-7 s; wet: --viscosity $VISC"
  echo "# gyrocomp $(git -C "$repo" describe --always --dirty 2>/dev/null || echo '(not a git checkout)'): $bin${build_note:+; $build_note}"
  echo "# gyrocomp cells \"$MODES\", fluids \"$FLUIDS\", plates \"$PLATES\"; ranks 1: ${rank_ok[1]:-not run}; ranks 2: ${rank_ok[2]:-not run}"
  if [ -n "$PROCS" ]; then
    echo "# $(peer_version liggghts 'LIGGGHTS-PUBLIC [0-9.]*'); LAMMPS $(peer_version lmp '[0-9]* [A-Z][a-z][a-z] [0-9]* - Update [0-9]*'); processes \"$PROCS\", grid ${GRID:-their own}"
  fi
  echo "# mpirun $MPIRUN_FLAGS -np P ($(mpirun --version 2>/dev/null | head -1))"
} >"$logs/header.txt"

# --- the rounds -----------------------------------------------------------------
start=$(date +%s)
cd "$work/data"
for rep in $(seq 1 "$REPS"); do
  echo "round $rep of $REPS, load average: $(cut -d' ' -f1-3 /proc/loadavg), $(( $(date +%s) - start )) s so far" >&2
  for n in $NS; do
    st=$(steps_for "$n")
    zp=$(cat "dense_$n.plate")
    for p in $PROCS; do
      launch=(); grid=()
      if [ "$p" != 1 ]; then
        launch=(mpirun "${MPI_FLAGS[@]}" -np "$p")
        if [ -n "$GRID" ]; then read -r gx gy gz <<<"$GRID"; grid=(-var px "$gx" -var py "$gy" -var pz "$gz"); fi
      fi
      echo "round $rep: LAMMPS and LIGGGHTS N=$n, $p process(es)" >&2
      log="$logs/p_lmp_N${n}_p${p}_r${rep}.log"
      timeout "$TIMEOUT" "${launch[@]}" lmp -in ../decks/lmp_time.in -var datafile "dense_$n.data" -var zplate "$zp" \
        -var neq "$WARMUP" -var ntime "$st" "${grid[@]}" -log "$log" -echo none -nocite >"$log.out" 2>&1 ||
        { note_failure "$log.out" $? lmp N=$n p=$p; failed=1; }
      log="$logs/p_lig_N${n}_p${p}_r${rep}.log"
      timeout "$TIMEOUT" "${launch[@]}" liggghts -in ../decks/lig_stiff.in -var datafile "dense_$n.data" -var zplate "$zp" \
        -var velmax 0.01 -var neq "$WARMUP" -var ntime "$st" "${grid[@]}" -log "$log" -echo none >"$log.out" 2>&1 ||
        { note_failure "$log.out" $? liggghts N=$n p=$p; failed=1; }
    done
    for fluid in $FLUIDS; do
      fflag=(); [ "$fluid" = wet ] && fflag=(--viscosity "$VISC")
      for plate in $PLATES; do
        pflag=(); [ "$plate" = servo ] && pflag=(--servo)
        for mode in $MODES; do
          log="$logs/g_${plate}_${fluid}_N${n}_${mode}_r${rep}.log"
          args=(--data "dense_$n.data" --plate-z "$zp" --warmup "$WARMUP" --steps "$st" --repeats 1 --dt 1e-7
                "${pflag[@]}" "${fflag[@]}")
          case $mode in
            t1) cmd=("$bin" "${args[@]}" --threads 1) ;;
            t2) cmd=("$bin" "${args[@]}" --threads 2) ;;
            r1|r2)
              np=${mode#r}
              if [ "${rank_ok[$np]:-}" != ok ]; then
                echo "# run_ranks: n/a: ${rank_ok[$np]:-not probed}" >"$log"
                continue
              fi
              cmd=(mpirun "${MPI_FLAGS[@]}" -np "$np" "$bin" "${args[@]}" --threads 1) ;;
            *) die "unknown mode $mode in GYROCOMP_MODES" ;;
          esac
          echo "round $rep: gyrocomp $plate $fluid N=$n $mode" >&2
          if timeout "$TIMEOUT" "${cmd[@]}" >"$log" 2>&1; then :; else
            note_failure "$log" $? "${cmd[@]}"
            # A rank cell that fails is n/a, not a failed run; the later rank cells
            # on as many ranks are skipped (a hang would cost RUN_TIMEOUT each).
            case $mode in t*) failed=1 ;; r*) rank_ok[${mode#r}]="a run failed ($(basename "$log"))" ;; esac
          fi
        done
      done
    done
  done
done
echo "rounds done in $(( $(date +%s) - start )) s" >&2

"$python" "$here/ranks_table.py" "$logs" --json "$work/ranks.json" || failed=1
echo
# The scaling model's 1- and 2-rank predictions against these figures (the ping-pong's MPI figures in).
"$python" "$here/scaling_model.py" check --measured "$work/ranks.json" ||
  echo "run_ranks.sh: scaling_model.py check failed (see above)" >&2
echo "logs: $logs; measured figures: $work/ranks.json" >&2
[ "$failed" = 0 ] || die "some runs failed (see above)"
