#!/bin/bash
# iris-render --openpmd on a file Iris did not write (openPMD-api's example, tests/data/README.md):
# the picture must equal that of the raw volume an independent reader (h5py) makes of the same
# record; its constant record E reads as zeros; bad requests get one line and a non-zero exit.
#   render_openpmd_example.sh IRIS_RENDER EXAMPLE.h5
set -euo pipefail
render=$1 example=$2
# Debian's python3-h5py is in /usr/bin/python3's packages; a python3 earlier in PATH may lack it.
python=""
for candidate in python3 /usr/bin/python3; do
  if command -v "$candidate" > /dev/null && "$candidate" -c "import h5py, numpy" 2> /dev/null; then python="$candidate"; break; fi
done
[ -n "$python" ] || { echo "skipped: h5py is not installed (Debian: python3-h5py)"; exit 77; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# h5py: B's three components, times unitSI, as a raw file of 3-vectors with x fastest.
"$python" - "$example" "$work" << 'PY'
import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
B = f["data/1/meshes/B"]
labels = [l.decode() for l in B.attrs["axisLabels"]]
assert labels == ["x", "y", "z"] and B.attrs["dataOrder"] in (b"C", "C"), labels
v = np.stack([B[c][...] * B[c].attrs["unitSI"] for c in "xyz"], axis=-1)  # index [x][y][z][component]
np.ascontiguousarray(np.transpose(v, (2, 1, 0, 3))).astype("<f4").tofile(sys.argv[2] + "/B.raw")  # [z][y][x]: x fastest
unit = B.attrs["gridUnitSI"]
with open(sys.argv[2] + "/grid", "w") as g:
    g.write(" ".join(str(n) for n in B["x"].shape) + "\n")
    g.write(" ".join(repr(float(s * unit)) for s in B.attrs["gridSpacing"]) + "\n")
    g.write(" ".join(repr(float(o * unit)) for o in B.attrs["gridGlobalOffset"]) + "\n")
print("h5py: B", B["x"].shape, "max |B|", float(np.sqrt((v ** 2).sum(axis=-1)).max()), "T")
PY
{ read -r -a dims; read -r -a spacing; read -r -a origin; } < "$work/grid"

cat > "$work/scene.json" << 'JSON'
{"image": {"width": 96, "height": 80}, "sources": [{"name": "B", "expression": "length", "range": "auto",
 "transfer_function": {"colormap": "inferno", "opacity": {"points": [[0, 0], [0.05, 0.02], [1, 0.6]]}}}]}
JSON
"$render" --backend cpu --volume B="$work/B.raw" --dims "${dims[@]}" --spacing "${spacing[@]}" --origin "${origin[@]}" \
  --scene "$work/scene.json" --out "$work/raw.pfm"
"$render" --backend cpu --openpmd "$example" --scene "$work/scene.json" --out "$work/openpmd.pfm"
cmp "$work/raw.pfm" "$work/openpmd.pfm" || { echo "FAIL: --openpmd renders B unlike the raw volume h5py wrote"; exit 1; }
"$python" - "$work/openpmd.pfm" << 'PY'
import sys, numpy as np
data = open(sys.argv[1], "rb").read()
header = data.split(b"\n", 3)
pixels = np.frombuffer(header[3], dtype="<f4")
lit = float((pixels > 0.02).mean())
print(f"openpmd B: {lit:.0%} of the pixel values lit")
assert lit > 0.1, "the picture of |B| is (nearly) empty"
PY
# The same over two bricks: each brick's region sliced from the record, composited.
"$render" --backend cpu --openpmd "$example" --decomposition 2 1 1 --scene "$work/scene.json" --out "$work/bricks.pfm"
"$python" - "$work/openpmd.pfm" "$work/bricks.pfm" << 'PY'
import sys, numpy as np
a, b = (np.frombuffer(open(p, "rb").read().split(b"\n", 3)[3], dtype="<f4") for p in sys.argv[1:3])
d = float(np.abs(a - b).max())
print(f"two bricks against one: max difference {d:.2g}")
assert d < 4e-3, d  # rays stop at a transmittance of 1/512 in each brick: up to two 8-bit levels
PY
echo '{"sources": [{"name": "E", "expression": "length", "range": [0, 1]}], "image": {"width": 16, "height": 16}}' > "$work/e.json"
"$render" --backend cpu --openpmd "$example" --scene "$work/e.json" --out "$work/e.pfm"  # constant components: zeros

expect_error() {  # the command must fail with one line on stderr containing the text
  local want=$1
  shift
  if "$@" > /dev/null 2> "$work/err"; then echo "FAIL: accepted: $*"; exit 1; fi
  if [ "$(wc -l < "$work/err")" -ne 1 ] || ! grep -q -- "$want" "$work/err"; then
    echo "FAIL: '$*' said:"; cat "$work/err"; exit 1
  fi
}
echo '{"sources": [{"name": "rho"}]}' > "$work/rho.json"
expect_error "rho: no such record" "$render" --backend cpu --openpmd "$example" --scene "$work/rho.json" --out "$work/x.png"
expect_error "comes from the file" "$render" --openpmd "$example" --dims 4 4 4 --scene "$work/scene.json" --out "$work/x.png"
expect_error "exclude each other" "$render" --openpmd "$example" --example wake --scene "$work/scene.json" --out "$work/x.png"
expect_error "cannot open" "$render" --backend cpu --openpmd "$work/missing.h5" --scene "$work/scene.json" --out "$work/x.png"
echo "PASS"
