#!/usr/bin/env python3
"""Opens iris_openpmd_sample's file with h5py (an outside reader) and checks what openPMD 1.1 and
ED-PIC require, and the values. Usage: check_openpmd_h5py.py FILE. Exit 77 (skipped) without h5py."""
import sys

try:
    import h5py
    import numpy as np
except ImportError:
    print("h5py is not installed (Debian: python3-h5py): skipping")
    sys.exit(77)

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def text(value):
    """h5py gives fixed-length strings as bytes."""
    if isinstance(value, (bytes, np.bytes_)):
        return value.decode("ascii")
    return str(value)


def texts(value):
    return [text(v) for v in value]


def attribute(obj, name):
    if name not in obj.attrs:
        check(False, f"{obj.name}: attribute {name} missing")
        return None
    return obj.attrs[name]


f = h5py.File(sys.argv[1], "r")
expected_root = {"openPMD": "1.1.0", "basePath": "/data/%T/", "meshesPath": "meshes/",
                 "particlesPath": "particles/", "iterationEncoding": "fileBased",
                 "iterationFormat": "sample_%T.h5", "software": "Iris"}
for name, value in expected_root.items():
    check(text(attribute(f, name)) == value, f"/{name} == {value}")
ext = attribute(f, "openPMDextension")
check(ext == 1 and ext.dtype == np.uint32, "/openPMDextension is uint32 1 (ED-PIC)")
for name in ("softwareVersion", "date"):
    check(len(text(attribute(f, name))) > 0, f"/{name} set")

check(list(f["data"].keys()) == ["42"], "one iteration, 42")
it = f["data/42"]
check(np.isclose(attribute(it, "time"), 42e-15), "time")
check(np.isclose(attribute(it, "dt"), 1e-15), "dt")
check(attribute(it, "timeUnitSI") == 1.0, "timeUnitSI")

meshes = it["meshes"]
check(text(attribute(meshes, "fieldSolver")) == "Yee", "fieldSolver")
check(texts(attribute(meshes, "fieldBoundary")) == ["open", "open", "open", "open", "periodic", "periodic"],
      "fieldBoundary (z, y, x; lower, upper)")
check(texts(attribute(meshes, "particleBoundary")) ==
      ["absorbing", "absorbing", "absorbing", "absorbing", "periodic", "periodic"], "particleBoundary")
check(text(attribute(meshes, "currentSmoothing")) == "none", "currentSmoothing")
check(text(attribute(meshes, "chargeCorrection")) == "none", "chargeCorrection")

i, j, k = np.meshgrid(np.arange(6), np.arange(4), np.arange(3), indexing="ij")
ex = (i + 10 * j + 100 * k).transpose(2, 1, 0)  # to (z, y, x): C order, x fastest
records = {
    "E": ({"x": (ex, [0, 0, 0.5]), "y": (-ex, [0, 0.5, 0]), "z": (np.full_like(ex, 0.5, dtype=float), [0.5, 0, 0])},
          2.0, [1, 1, -3, -1, 0, 0, 0]),
    "rho": ({None: (np.ones_like(ex), [0.5, 0.5, 0.5])}, 1e-3, [-3, 0, 1, 1, 0, 0, 0]),
}
for name, (components, unit_si, dimension) in records.items():
    record = meshes[name]
    check(text(attribute(record, "geometry")) == "cartesian", f"{name} geometry")
    check(text(attribute(record, "dataOrder")) == "C", f"{name} dataOrder")
    check(texts(attribute(record, "axisLabels")) == ["z", "y", "x"], f"{name} axisLabels")
    check(np.allclose(attribute(record, "gridSpacing"), [3e-6, 2e-6, 1e-6], rtol=1e-12, atol=0), f"{name} gridSpacing")
    check(np.allclose(attribute(record, "gridGlobalOffset"), [0, 10e-6, 0], rtol=1e-12, atol=0),
          f"{name} gridGlobalOffset")
    check(attribute(record, "gridUnitSI") == 1.0, f"{name} gridUnitSI")
    check(list(attribute(record, "unitDimension")) == dimension, f"{name} unitDimension")
    check(attribute(record, "timeOffset") == 0.0, f"{name} timeOffset")
    check(text(attribute(record, "fieldSmoothing")) == "none", f"{name} fieldSmoothing")
    for component, (values, position) in components.items():
        dataset = record if component is None else record[component]
        label = name if component is None else f"{name}/{component}"
        check(dataset.shape == (3, 4, 6), f"{label} shape (z, y, x)")
        check(dataset.dtype == np.float32, f"{label} float32")
        check(attribute(dataset, "unitSI") == unit_si, f"{label} unitSI")
        check(list(attribute(dataset, "position")) == position, f"{label} position (z, y, x)")
        check(np.array_equal(dataset[()], values), f"{label} values")

if failures:
    print(f"{len(failures)} checks failed")
    sys.exit(1)
print("h5py: every openPMD attribute and value checked")
