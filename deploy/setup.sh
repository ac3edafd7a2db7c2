#!/usr/bin/env bash
# Installs every Debian package gyrocomp needs and builds it into build/.
# Idempotent: a second run installs nothing new and rebuilds only what changed.
# Usage: deploy/setup.sh [--no-build]
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libeigen3-dev libsqlite3-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev
  python3-grpcio python3-protobuf python3-numpy python3-matplotlib python3-pytest
  python3-venv python3-setuptools python3-wheel  # pip install ./client/python, offline
  python3-vtk9 python3-ase  # the tests read snapshots back with VTK's and ASE's readers
  openssl  # the daemon's TLS tests make a self-signed certificate
  slurm-wlm munge  # gyrocompd --slurm; the tests run a one-node cluster (tests/slurm/)
  openmpi-bin libopenmpi-dev  # one job on several processes (GYROCOMP_MPI); the tests run mpirun (tests/mpi/)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

[ "${1:-}" = "--no-build" ] && exit 0
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
