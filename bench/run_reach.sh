#!/usr/bin/env bash
# Reach as a tracked figure (issue 24, item 4): simulated seconds of stage IV
# per CPU core-hour for the study's baseline point (100 kPa, 30 rpm, 100 cP)
# at the `reduced` and `letter` sizes, stage IV cut short. See bench/reach.py.
#
#   bench/run_reach.sh                          # both sizes, their default durations
#   bench/run_reach.sh --size letter --duration 0.003 --force
#
# GYROCOMP_BUILD (default build) is the build folder: its python/ holds the
# client's generated code, its server/gyrocomp-sim the engine. Results are
# cached in $GYROCOMP_REACH_DIR (default /tmp/gyrocomp-reach).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${GYROCOMP_BUILD:-$root/build}
export PYTHONPATH="$build/python${PYTHONPATH:+:$PYTHONPATH}"
export GYROCOMP_SIM=${GYROCOMP_SIM:-$build/server/gyrocomp-sim}
exec /usr/bin/python3 "$root/bench/reach.py" "$@"
