#!/usr/bin/env bash
# The letter's study on a Slurm cluster, in one command (docs/cluster.md):
# starts gyrocompd --slurm on this (login or head) node unless one answers
# already, and submits the study's sweeps to it; the daemon then keeps up to
# slurm-max-workers gyrocomp-worker jobs in Slurm until every point is done.
# Running it again submits nothing twice (the sweeps' request ids): it
# reports where the study stands.
#
# Usage: deploy/slurm/letter_study.sh [--config FILE] [--size letter|reduced|quick]
#                                     [--build-dir DIR] [--out DIR]
#   --config  gyrocompd's config (default deploy/slurm/gyrocompd.slurm.example.json:
#             edit the partition, account, paths and TLS files first)
#   --size    the study's size (default letter: about 1100 core-hours)
#   --out     where the manifest goes (default study-<size>/)
set -euo pipefail
cd "$(dirname "$0")/../.."
config=deploy/slurm/gyrocompd.slurm.example.json
size=letter
build=build
out=""
while (($#)); do
  case "$1" in
    --config) config=$2; shift ;;
    --size) size=$2; shift ;;
    --build-dir) build=$2; shift ;;
    --out) out=$2; shift ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "letter_study: unknown option '$1' (see --help)" >&2; exit 64 ;;
  esac
  shift
done
out=${out:-study-$size}
address=${GYROCOMP_ADDRESS:-127.0.0.1:50051}
mkdir -p "$out"

if ! "$build/client/cli/gyrocomp" --address "$address" server-info >/dev/null 2>&1; then
  echo "letter_study: starting gyrocompd --slurm ($config), log in $out/gyrocompd.log"
  nohup "$build/server/daemon/gyrocompd" --config "$config" >"$out/gyrocompd.log" 2>&1 &
  for _ in $(seq 50); do
    "$build/client/cli/gyrocomp" --address "$address" server-info >/dev/null 2>&1 && break
    sleep 0.2
  done
fi
GYROCOMP_ADDRESS=$address PYTHONPATH="$build/python" /usr/bin/python3 -m gyrocomp study letter \
  --size "$size" --manifest "$out/manifest.json"
echo "letter_study: submitted; watch with: $build/client/cli/gyrocomp --address $address sweep list"
echo "  report when done: PYTHONPATH=$build/python /usr/bin/python3 -m gyrocomp study report --manifest $out/manifest.json --out $out"
