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
  --openPMD.file run_%T.h5 --openPMD.particleStride 2 --output "$dir/new/run" --quiet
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
    dt = it.attrs["dt"]
    assert abs(meshes["J"].attrs["timeOffset"] + 0.5 * dt) < 1e-6 * dt, "J is of the half step before"
    assert meshes["E"].attrs["timeOffset"] == 0 and meshes["B"].attrs["timeOffset"] == 0
    assert list(meshes["rho"].attrs["position"]) == [0, 0, 0], "rho sits on the nodes"
    # Particles (every 2nd, --openPMD.particleStride 2): ED-PIC's records with their attributes and
    # values: the electrons' charge and mass, positions inside the window, the weighting doubled.
    sp = it["particles"]["electrons"]
    for key, value in (("particleShape", 2.0), ("currentDeposition", b"Esirkepov"), ("particlePush", b"Boris"),
                       ("particleInterpolation", b"uniform"), ("particleSmoothing", b"none")):
        assert sp.attrs[key] == value, (key, sp.attrs[key])
    n = sp["weighting"].shape[0]
    assert n > 0
    for record, power, macro in (("position", 0, 0), ("positionOffset", 0, 0), ("momentum", 1, 0), ("weighting", 1, 1),
                                 ("charge", 1, 0), ("mass", 1, 0)):
        r = sp[record]
        assert r.attrs["weightingPower"] == power and r.attrs["macroWeighted"] == macro, record
        assert "unitDimension" in r.attrs and "timeOffset" in r.attrs, record
    assert abs(sp["charge"].attrs["value"] + 1.602176634e-19) < 1e-27 and sp["charge"].attrs["shape"][0] == n
    assert abs(sp["mass"].attrs["value"] - 9.1093837015e-31) < 1e-38
    assert abs(sp["momentum"].attrs["timeOffset"] + 0.5 * dt) < 1e-6 * dt
    cell = [meshes["E"].attrs["gridSpacing"][2 - a] for a in range(3)]
    offset = [meshes["E"].attrs["gridGlobalOffset"][2 - a] for a in range(3)]
    for a, c in enumerate("xyz"):
        frac, whole = sp["position"][c][:], sp["positionOffset"][c][:]
        assert frac.min() >= 0 and frac.max() < 1, c
        assert abs(sp["position"][c].attrs["unitSI"] - cell[a]) < 1e-15 and abs(sp["positionOffset"][c].attrs["unitSI"] - cell[a]) < 1e-15
        x = (whole + frac) * cell[a]
        size = meshes["E"]["x"].shape[2 - a] * cell[a]
        assert x.min() >= offset[a] - 1e-12 and x.max() <= offset[a] + size + 1e-12, (c, x.min(), x.max())
    # The lwfa weighting is n0 dx dy dz / ppc at full density: twice that with the stride.
    w = sp["weighting"][:]
    full = 1e26 * cell[0] * cell[1] * cell[2] / 2
    assert abs(w.max() / (2 * full) - 1) < 1e-5, (w.max(), full)
print("openPMD output of iris-sim: steps 10 and 20 readable by h5py with the required attributes and values, particles included")
PY

# Gauss's law from the output alone: in a periodic thermal plasma (2 ranks, 2 smoothing passes)
# div E = rho/eps0 on the nodes, E_x at (i+1/2, j, k) and rho at (i, j, k).
"$2" --oversubscribe -np 2 "$1" --scenario thermal -d 2 1 1 -g 16 8 8 --ppc 2 --temperature 10 --smoothing 2 -s 20 \
  --openPMD.period 20 --openPMD.file gauss_%T.h5 --output "$dir/gauss" --quiet
"$python" - "$dir/gauss/gauss_20.h5" <<'PY'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
m = f["/data/20/meshes"]
assert m.attrs["currentSmoothing"] == b"Binomial"
eps0 = 8.8541878128e-12
d = m["E"].attrs["gridSpacing"]  # z, y, x
E = [m["E"][c][:] * m["E"][c].attrs["unitSI"] for c in "xyz"]  # arrays [z, y, x]
rho = m["rho"][:] * m["rho"].attrs["unitSI"]
div = ((E[0] - np.roll(E[0], 1, axis=2)) / d[2] + (E[1] - np.roll(E[1], 1, axis=1)) / d[1] +
       (E[2] - np.roll(E[2], 1, axis=0)) / d[0])
scale = 1.602176634e-19 * 1e25 / eps0  # e n0 / eps0 of the configured density
residual = np.abs(div - rho / eps0).max() / scale
print(f"Gauss's law from the openPMD output (periodic, 2 ranks, smoothing 2): max |div E - rho/eps0| / (e n0/eps0) = {residual:.3g}")
assert residual < 1e-5, residual
PY
