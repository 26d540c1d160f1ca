#!/bin/bash
# Debian packages Iris builds and tests with. Installs only what is missing (no network when all is there).
set -euo pipefail
packages="cmake make g++ clang libclang-rt-dev libomp-dev pkg-config python3 libgtest-dev libpng-dev nlohmann-json3-dev libopenmpi-dev openmpi-bin libhdf5-dev python3-h5py"
missing=""
for p in $packages; do dpkg -s "$p" > /dev/null 2>&1 || missing="$missing $p"; done
if [ -n "$missing" ]; then
  echo "installing:$missing"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq $missing > /dev/null
fi
