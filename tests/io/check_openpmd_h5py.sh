#!/bin/bash
# ctest driver: writes a sample under mpirun (2 ranks), then checks it with h5py.
#   check_openpmd_h5py.sh SAMPLE_WRITER MPIEXEC
# Debian's python3-h5py lives in /usr/bin/python3's packages; a python3 earlier in PATH (pyenv,
# venv) may lack it, so the first interpreter that imports h5py is used. None: exit 77 (skipped).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
python=""
for candidate in python3 /usr/bin/python3; do
  if command -v "$candidate" > /dev/null && "$candidate" -c "import h5py" 2> /dev/null; then python="$candidate"; break; fi
done
if [ -z "$python" ]; then echo "h5py is not installed (Debian: python3-h5py): skipping"; exit 77; fi
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
"$2" --oversubscribe -np 2 "$1" "$dir"
"$python" "$here/check_openpmd_h5py.py" "$dir/sample_42.h5"
