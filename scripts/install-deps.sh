#!/bin/bash
# Debian packages Iris builds and tests with. Installs only what is missing (no network when all is there).
set -euo pipefail
packages="cmake make g++ clang libclang-rt-dev libomp-dev pkg-config python3 libgtest-dev libpng-dev nlohmann-json3-dev libopenmpi-dev openmpi-bin libturbojpeg0-dev libboost-dev ffmpeg libhdf5-dev python3-h5py"
missing=""
# The browser client's test: Node for playwright-core (web/package.json), Debian's Chromium.
packages="$packages chromium nodejs npm"
for p in $packages; do
  dpkg -s "$p" > /dev/null 2>&1 && continue
  [ "$p" = npm ] && command -v npm > /dev/null && continue  # NodeSource's nodejs package carries npm
  missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "installing:$missing"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq $missing > /dev/null
fi
