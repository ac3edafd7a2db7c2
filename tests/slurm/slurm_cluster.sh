#!/usr/bin/env bash
# A one-node Slurm cluster for the tests: munged, slurmctld and slurmd on
# this machine, as root, every file (config, key, sockets, state, logs) in
# one folder, on ports of its own, so that it touches nothing of the
# system's own Slurm or munge (if any).
#
# Usage: slurm_cluster.sh start DIR [CPUS]   # prints "export SLURM_CONF=DIR/slurm.conf"
#        slurm_cluster.sh stop DIR
#        slurm_cluster.sh check              # exit 0 if it can run here, 77 (skip) with why
# Ports: GYROCOMP_SLURM_PORT (slurmctld, default 16817) and the next one (slurmd).
set -euo pipefail

cmd=${1:-}
dir=${2:-}

check() {
  local missing=()
  for tool in munged mungekey slurmctld slurmd sbatch squeue scancel scontrol; do
    command -v "$tool" >/dev/null 2>&1 || [ -x "/usr/sbin/$tool" ] || missing+=("$tool")
  done
  if ((${#missing[@]})); then
    echo "slurm_cluster: ${missing[*]} not installed (apt-get install -y slurm-wlm munge; deploy/setup.sh does it)" >&2
    return 77
  fi
  if [ "$(id -u)" -ne 0 ]; then
    echo "slurm_cluster: the one-node cluster runs its daemons as root; run the Slurm tests as root" >&2
    return 77
  fi
}

stop() {
  # Only the daemons this folder started, by the pids they wrote.
  for name in slurmd slurmctld munged; do
    local pidfile="$dir/$name.pid"
    [ -f "$pidfile" ] || continue
    local pid
    pid=$(cat "$pidfile" 2>/dev/null || true)
    if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$pidfile"
  done
}

start() {
  local cpus=${3:-2}
  local port=${GYROCOMP_SLURM_PORT:-16817}
  local node
  node=$(hostname -s)
  export PATH="$PATH:/usr/sbin"
  mkdir -p "$dir/ctld" "$dir/spool" "$dir/munge"
  chmod 0700 "$dir/munge"
  stop  # a cluster left over from an aborted run of the same folder

  # munge: a key of our own, a socket of our own.
  [ -f "$dir/munge/munge.key" ] || mungekey --create --keyfile="$dir/munge/munge.key" 2>/dev/null ||
    dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 0400 "$dir/munge/munge.key"
  munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
    --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/munge.seed"

  cat >"$dir/slurm.conf" <<CONF
# Written by tests/slurm/slurm_cluster.sh: one node, $cpus CPUs, root.
ClusterName=gyrocomptest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/ctld
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
# No cgroups in a container: track processes by their parent, bind nothing.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
# Quick turnarounds for tests: SIGKILL 5 s after scancel's SIGTERM; finished
# jobs stay in squeue for 10 minutes, so their end state can be read.
KillWait=5
MinJobAge=600
SchedulerParameters=sched_interval=2
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=1 State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$dir/slurm.conf"
  slurmctld -f "$SLURM_CONF" -i
  slurmd -f "$SLURM_CONF"
  # Up when the node takes jobs.
  for _ in $(seq 150); do
    if sinfo -h -N -o '%T' 2>/dev/null | grep -Eq '^(idle|mixed|allocated)'; then
      echo "export SLURM_CONF=$SLURM_CONF"
      return 0
    fi
    sleep 0.2
  done
  echo "slurm_cluster: the node did not come up in 30 s; logs in $dir" >&2
  sinfo -N -l >&2 || true
  tail -n 20 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
  stop
  return 1
}

case "$cmd" in
  check) check ;;
  start) [ -n "$dir" ] || { echo "usage: $0 start DIR [CPUS]" >&2; exit 64; }
         check; mkdir -p "$dir"; dir=$(cd "$dir" && pwd); start "$@" ;;
  stop)  [ -n "$dir" ] || { echo "usage: $0 stop DIR" >&2; exit 64; }
         dir=$(cd "$dir" && pwd); stop ;;
  *) echo "usage: $0 start DIR [CPUS] | stop DIR | check" >&2; exit 64 ;;
esac
