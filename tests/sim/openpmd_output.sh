#!/bin/bash
# iris-sim's openPMD output from outside: an LWFA run over 2 ranks with a moving window writes
# --openPMD.period files; h5py (an outside reader) finds the records and the attributes the
# standard requires, the bricks of both ranks joined into whole datasets.
#   openpmd_output.sh IRIS_SIM MPIEXEC
set -euo pipefail
python=""
for candidate in python3 /usr/bin/python3; do
  if command -v "$candidate" > /dev/null && "$candidate" -c "import h5py" 2> /dev/null; then python="$candidate"; break; fi
done
if [ -z "$python" ]; then echo "h5py is not installed (Debian: python3-h5py): skipping"; exit 77; fi
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
# The output folder does not exist yet: iris-sim makes it (with its parents) before the first step.
"$2" --oversubscribe -np 2 "$1" --scenario lwfa -d 1 2 1 -g 16 192 16 -s 20 -m --openPMD.period 10 \
  --openPMD.file run_%T.h5 --output "$dir/new/run" --quiet
"$python" - "$dir/new/run" <<'PY'
import sys, h5py
d = sys.argv[1]
for step in (10, 20):
    f = h5py.File(f"{d}/run_{step}.h5", "r")
    assert f.attrs["openPMD"] == b"1.1.0" and f.attrs["openPMDextension"] == 1, dict(f.attrs)
    assert f.attrs["iterationEncoding"] == b"fileBased"
    it = f[f"/data/{step}"]
    for key in ("time", "dt", "timeUnitSI"):
        assert key in it.attrs, key
    meshes = it["meshes"]
    assert {"E", "B", "J", "electrons_charge_density"} <= set(meshes.keys()), list(meshes.keys())
    for name in ("E", "B", "J"):
        m = meshes[name]
        for key in ("unitDimension", "gridSpacing", "gridGlobalOffset", "axisLabels", "geometry", "dataOrder",
                    "gridUnitSI", "timeOffset", "fieldSmoothing"):
            assert key in m.attrs, (name, key)
        assert [a.decode() if isinstance(a, bytes) else a for a in m.attrs["axisLabels"]] == ["z", "y", "x"]
        for c in "xyz":
            assert m[c].shape == (16, 192, 16), (name, c, m[c].shape)
            assert "unitSI" in m[c].attrs and "position" in m[c].attrs, (name, c)
    e = meshes["E"]
    assert abs(e["z"][:]).max() > 0 or abs(e["x"][:]).max() > 0, "the laser left no field"
print("openPMD output of iris-sim: steps 10 and 20 readable by h5py with the required attributes")
PY
