#!/usr/bin/env bash
# Throughput of one sweep through gyrocompd's local pool (2 workers) and
# through 2 Slurm workers (1 CPU each) on the same machine, a one-node
# Slurm cluster started here (tests/slurm/slurm_cluster.sh; as root). The
# order is local, Slurm, local, so that a change of the machine's load
# shows as a difference between the two local runs. bench/RESULTS.md.
#
# Usage: bench/slurm/run_throughput.sh [BUILD_DIR] [POINTS]
#   POINTS pressures of bench/slurm/sweep_base.json (default 4: two rounds
#   of two jobs of about 25 s on one core each).
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
points=${2:-4}
work=$(mktemp -d /tmp/gyrocomp-slurm-bench.XXXXXX)
pressures=$(seq -s, 10 1 $((10 + points - 1)) | sed 's/,/kPa,/g')kPa

cleanup() {
  [ -n "${daemon_pid:-}" ] && kill "$daemon_pid" 2>/dev/null && wait "$daemon_pid" 2>/dev/null || true
  [ -f "$work/cluster/slurm.conf" ] && SLURM_CONF="$work/cluster/slurm.conf" scancel --user="$(id -un)" 2>/dev/null || true
  sleep 1
  bash tests/slurm/slurm_cluster.sh stop "$work/cluster" || true
  rm -rf "$work"
}
trap cleanup EXIT

eval "$(bash tests/slurm/slurm_cluster.sh start "$work/cluster" 2)"

# Starts gyrocompd with "$@", runs the sweep with --watch, prints its wall
# seconds and the sum of its jobs' own run times (RunStatistics.wall_seconds).
run_sweep() {
  local name=$1
  shift
  rm -rf "$work/$name"
  mkdir -p "$work/$name"
  "$build/server/daemon/gyrocompd" --listen 127.0.0.1:0 --data-dir "$work/$name" "$@" \
    >"$work/$name/gyrocompd.log" 2>&1 &
  daemon_pid=$!
  local port=""
  for _ in $(seq 100); do
    port=$(grep -oP '\(port \K[0-9]+' "$work/$name/gyrocompd.log" || true)
    [ -n "$port" ] && break
    sleep 0.1
  done
  local start end
  start=$(date +%s.%N)
  "$build/client/cli/gyrocomp" --address "127.0.0.1:$port" sweep --spec bench/slurm/sweep_base.json \
    --pressure "$pressures" --watch --poll 0.2 >"$work/$name/watch.txt"
  end=$(date +%s.%N)
  local sweep_id busy
  sweep_id=$(sed -n 's/^submitted sweep \([0-9a-f]*\):.*/\1/p' "$work/$name/watch.txt")
  busy=$("$build/client/cli/gyrocomp" --address "127.0.0.1:$port" sweep show "$sweep_id" --json |
    /usr/bin/python3 -c '
import json, subprocess, sys
build, address = sys.argv[1], sys.argv[2]
total = 0.0
sweep = json.load(sys.stdin)
for job in sweep.get("jobIds", sweep.get("job_ids", [])):
    result = json.loads(subprocess.check_output([build + "/client/cli/gyrocomp", "--address", address, "result", job, "--json"]))
    statistics = result["gyratory"]["statistics"]
    total += float(statistics.get("wallSeconds", statistics.get("wall_seconds", 0)))
print(f"{total:.2f}")' "$build" "127.0.0.1:$port")
  kill "$daemon_pid"
  wait "$daemon_pid" || true
  daemon_pid=""
  awk -v a="$start" -v b="$end" -v busy="$busy" 'BEGIN { printf "%.2f %s\n", b - a, busy }'
}

local1=$(run_sweep local1 --workers 2)
slurm=$(run_sweep slurm --workers 0 --worker-listen 127.0.0.1:0 --slurm --slurm-max-workers 2 \
  --slurm-cpus-per-worker 1 --slurm-worker "$build/server/worker/gyrocomp-worker" \
  --slurm-script deploy/slurm/gyrocomp-worker.sbatch --slurm-poll-s 0.5)
local2=$(run_sweep local2 --workers 2)

# Per run: the sweep's wall time and its jobs' own run times. Two worker
# slots, so the share of slot time outside a job's run is 1 - busy / (2 wall):
# the daemon's and (for Slurm) sbatch's, the workers' start and the leases'.
LC_ALL=C awk -v a="$local1" -v s="$slurm" -v b="$local2" -v n="$points" -v load="$(cut -d' ' -f1-3 /proc/loadavg)" 'BEGIN {
  split(a, A, " "); split(s, S, " "); split(b, B, " ")
  l = (A[1] + B[1]) / 2
  printf "sweep of %d points: local pool (2 workers) %.1f s and %.1f s, 2 Slurm workers %.1f s\n", n, A[1], B[1], S[1]
  printf "throughput: local %.1f jobs/h, Slurm %.1f jobs/h; Slurm takes %+.1f%% of the local mean (load average after: %s)\n", 3600 * n / l, 3600 * n / S[1], 100 * (S[1] - l) / l, load
  printf "slot time outside the jobs'"'"' runs: local %.1f%% and %.1f%%, Slurm %.1f%% (jobs'"'"' own run times: local %.1f s and %.1f s, Slurm %.1f s)\n", 100 * (1 - A[2] / (2 * A[1])), 100 * (1 - B[2] / (2 * B[1])), 100 * (1 - S[2] / (2 * S[1])), A[2], B[2], S[2]
}'
