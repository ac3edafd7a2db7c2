#!/bin/bash
# One gyrocomp-worker as a Slurm job (docs/cluster.md). gyrocompd --slurm
# submits this script with --slurm-script, putting on the sbatch command
# line its own --job-name (how it finds its workers again after a restart),
# --cpus-per-task, --partition, --account, --time and --output, which
# override the defaults below, and passing the worker's flags as arguments:
#   --daemon HOST:PORT --cpus N [--slurm-worker-args ...]
# For jobs with ranks N > 1 it submits --ntasks=N and sets GYROCOMP_LAUNCH
# (srun --mpi=pmix, --slurm-srun-args), which starts the worker as N MPI
# ranks. It can also be submitted by hand to add a worker to a daemon:
#   sbatch deploy/slurm/gyrocomp-worker.sbatch --daemon head-node:50052
#   sbatch --ntasks=2 --export=ALL,GYROCOMP_LAUNCH="srun --mpi=pmix" \
#       deploy/slurm/gyrocomp-worker.sbatch --daemon head-node:50052   # jobs of 2 ranks
#
#SBATCH --job-name=gyrocomp-worker
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=04:00:00
# scancel and the time limit send SIGTERM, then SIGKILL after the cluster's
# KillWait (often 30 s): the worker checkpoints its job and hands it back in
# that time. --signal asks for a warning before the time limit as well.
#SBATCH --signal=B:TERM@60
set -euo pipefail

worker=${GYROCOMP_WORKER:-gyrocomp-worker}
echo "gyrocomp-worker on $(hostname) in Slurm job ${SLURM_JOB_ID:-?} with ${SLURM_CPUS_PER_TASK:-?} CPUs"
# exec: the worker itself (or srun, which passes them on to every rank) gets Slurm's signals.
# shellcheck disable=SC2086  # GYROCOMP_LAUNCH is a command and its flags
exec ${GYROCOMP_LAUNCH:-} "$worker" "$@"
