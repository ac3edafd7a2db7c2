#!/usr/bin/env bash
# The newcomer's end-to-end run: set up and build, start gyrocompd on
# loopback with its SQLite file in a local data folder, submit the default
# job (the letter's baseline case) through the `gyrocomp` CLI with live
# progress, print the fitted laws and time scales, and write the curve as
# CSV and PNG plots. The daemon is stopped on exit, whatever happens.
#
# Usage: deploy/quickstart.sh [--quick] [--no-setup] [--build-dir DIR]
#                             [--data-dir DIR] [--port PORT] [--spec FILE]
#   --quick      a tiny job (docs/examples/quickstart_quick.json, seconds) instead
#                of the default job (docs/examples/default.json, minutes); CI runs it
#   --no-setup   skip deploy/setup.sh (packages installed, build up to date)
#   --build-dir  where gyrocompd and gyrocomp are built (default: build)
#   --data-dir   the daemon's data folder and the outputs (default: data/quickstart)
#   --port       loopback port for gyrocompd (default: 50051; 0: any free port)
#   --spec       submit this job spec instead
set -euo pipefail
cd "$(dirname "$0")/.."

quick=0
setup=1
build_dir=build
data_dir=data/quickstart
port=50051
spec=""
while (($#)); do
  case "$1" in
    --quick) quick=1 ;;
    --no-setup) setup=0 ;;
    --build-dir) build_dir="$2"; shift ;;
    --data-dir) data_dir="$2"; shift ;;
    --port) port="$2"; shift ;;
    --spec) spec="$2"; shift ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "quickstart: unknown option '$1' (see --help)" >&2; exit 64 ;;
  esac
  shift
done
if [ -z "$spec" ]; then
  if ((quick)); then spec=docs/examples/quickstart_quick.json; else spec=docs/examples/default.json; fi
fi

PY=/usr/bin/python3  # Debian's Python: it sees python3-grpcio, numpy and matplotlib
if ((setup)); then bash deploy/setup.sh; fi

gyrocompd="$build_dir/server/daemon/gyrocompd"
gyrocomp="$build_dir/client/cli/gyrocomp"
for b in "$gyrocompd" "$gyrocomp"; do
  [ -x "$b" ] || { echo "quickstart: $b is not built (run without --no-setup)" >&2; exit 1; }
done
export PYTHONPATH="$build_dir/python${PYTHONPATH:+:$PYTHONPATH}"

if [ "$port" = 0 ]; then
  port=$($PY -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
fi
export GYROCOMP_ADDRESS="127.0.0.1:$port"
mkdir -p "$data_dir"

echo "== starting gyrocompd on $GYROCOMP_ADDRESS (store $data_dir/jobs.sqlite, log $data_dir/gyrocompd.log)"
"$gyrocompd" --listen "$GYROCOMP_ADDRESS" --data-dir "$data_dir" --workers 1 \
  >"$data_dir/gyrocompd.log" 2>&1 &
daemon=$!
stop_daemon() {
  if kill -0 "$daemon" 2>/dev/null; then
    kill -TERM "$daemon" 2>/dev/null || true
    wait "$daemon" 2>/dev/null || true
  fi
}
trap stop_daemon EXIT

# Ready when it answers; give up after 30 s, showing its log.
for _ in $(seq 1 150); do
  if "$gyrocomp" server-info >/dev/null 2>&1; then break; fi
  if ! kill -0 "$daemon" 2>/dev/null; then
    echo "quickstart: gyrocompd exited at start:" >&2; cat "$data_dir/gyrocompd.log" >&2; exit 1
  fi
  sleep 0.2
done
"$gyrocomp" server-info

echo "== submitting $spec (live progress below)"
"$gyrocomp" submit --spec "$spec" --watch --id-file "$data_dir/job_id"
job=$(cat "$data_dir/job_id")

echo "== result of job $job"
"$gyrocomp" result "$job"
echo "== fitted compaction laws"
"$gyrocomp" fit "$job"

"$gyrocomp" result "$job" --csv >"$data_dir/curve.csv"
"$gyrocomp" result "$job" --gyrations >"$data_dir/gyrations.csv"
"$gyrocomp" result "$job" --json >"$data_dir/result.json"
$PY -m gyrocomp plot "$job" --kind curve --x t --out "$data_dir/curve.png"
$PY -m gyrocomp plot "$job" --kind fits --out "$data_dir/fits.png"
$PY -m gyrocomp plot "$job" --kind histogram --out "$data_dir/histograms.png"
# The specimen itself: its snapshots for ParaView and OVITO, and two pictures.
"$gyrocomp" snapshot "$job"
mkdir -p "$data_dir/snapshots"
"$gyrocomp" snapshot "$job" --vtk "$data_dir/snapshots/series.pvd" \
  --lammps "$data_dir/snapshots/series.dump" >/dev/null
$PY -m gyrocomp picture "$job" --section "$data_dir/section.png" --stages "$data_dir/stages.png" >/dev/null

echo "== wrote $data_dir/curve.csv, gyrations.csv, result.json, curve.png, fits.png, histograms.png,"
echo "   section.png, stages.png and snapshots/ (series.pvd for ParaView, series.dump for OVITO)"
echo "   curve.png: phi of the whole specimen and of its core (2 d from the walls) against t"
echo "   section.png: a vertical section of the specimen at the end, spheres coloured by contact force,"
echo "   the strong force chains drawn over; stages.png: the four stages (fill, settled, tilted, loaded)"
echo "== the full picture: docs/study/README.md, the letter's curves in its 20 d mold over decades of"
echo "   T_hat. A longer run costs about 100 s of one core per gyration of this job"
echo "   ($gyrocomp submit --spec $spec --duration 1.2s --watch: two gyrations);"
echo "   a letter-size point about 3 core-hours per simulated second (docs/study/README.md)."
echo "   (the daemon stops now; its store $data_dir/jobs.sqlite keeps the job: start gyrocompd"
echo "    with --data-dir $data_dir and run '$gyrocomp show $job' to see it again)"
