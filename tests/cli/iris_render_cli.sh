#!/bin/bash
# iris-render from the outside: it renders, writes valid PFM/PNG, and answers bad input with one
# line naming the problem and a non-zero exit.
set -u
render=$1
examples=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
failures=0 passed=0
pass() { passed=$((passed + 1)); }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

cat > "$dir/scene.json" <<'JSON'
{"image": {"width": 64, "height": 48}, "sources": [{"name": "rho", "transfer_function": {"colormap": "viridis", "opacity": 0.2}}]}
JSON
# A 16x12x8 ramp volume written by the test itself (float32 little-endian, x fastest).
python3 - "$dir/rho.raw" <<'PY'
import struct, sys
nx, ny, nz = 16, 12, 8
with open(sys.argv[1], "wb") as f:
    f.write(struct.pack("<%df" % (nx * ny * nz), *[(i + j + k) / 36.0 for k in range(nz) for j in range(ny) for i in range(nx)]))
PY

if "$render" --volume rho="$dir/rho.raw" --dims 16 12 8 --scene "$dir/scene.json" --out "$dir/a.pfm" --timings > "$dir/t.json"; then
  head -c 2 "$dir/a.pfm" | grep -q PF && pass || fail "PFM magic"
  python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['raycast_ms']>=0 and d['width']==64" "$dir/t.json" && pass || fail "--timings JSON"
else
  fail "render to PFM"
fi
"$render" --volume rho="$dir/rho.raw" --dims 16 12 8 --scene "$dir/scene.json" --out "$dir/a.png" --decomposition 2 2 1 && \
  head -c 8 "$dir/a.png" | od -c | grep -q "P   N   G" && pass || fail "render to PNG with a decomposition"
"$render" --example wake --dims 24 48 24 --scene "$examples/wake.json" --out "$dir/w.png" && pass || fail "built-in example"

# Bad input: exit non-zero, exactly one line on stderr, naming the problem.
expect_error() {
  local pattern=$1; shift
  "$render" "$@" > /dev/null 2> "$dir/err"
  local code=$?
  local lines; lines=$(wc -l < "$dir/err")
  if [ "$code" -ne 0 ] && [ "$lines" -eq 1 ] && grep -q -- "$pattern" "$dir/err"; then pass
  else fail "expected one line matching '$pattern', exit $code: $(cat "$dir/err")"; fi
}
expect_error "missing.raw" --volume rho="$dir/missing.raw" --dims 16 12 8 --scene "$dir/scene.json" --out "$dir/x.pfm"
expect_error "bytes" --volume rho="$dir/rho.raw" --dims 16 12 9 --scene "$dir/scene.json" --out "$dir/x.pfm"
echo '{"mode": "glow", "sources": [{"name": "rho"}]}' > "$dir/bad_mode.json"
expect_error "mode" --volume rho="$dir/rho.raw" --dims 16 12 8 --scene "$dir/bad_mode.json" --out "$dir/x.pfm"
echo '{"camera": {"positon": [0,0,5]}, "sources": [{"name": "rho"}]}' > "$dir/bad_key.json"
expect_error "camera.positon" --volume rho="$dir/rho.raw" --dims 16 12 8 --scene "$dir/bad_key.json" --out "$dir/x.pfm"
printf '{"camera": {"position": [0, NaN, 5]}, "sources": [{"name": "rho"}]}' > "$dir/nan.json"
expect_error "JSON" --volume rho="$dir/rho.raw" --dims 16 12 8 --scene "$dir/nan.json" --out "$dir/x.pfm"
echo '{"sources": [{"name": "other"}]}' > "$dir/bad_source.json"
expect_error "no field 'other'" --volume rho="$dir/rho.raw" --dims 16 12 8 --scene "$dir/bad_source.json" --out "$dir/x.pfm"
expect_error "must end in .pfm or .png" --volume rho="$dir/rho.raw" --dims 16 12 8 --scene "$dir/scene.json" --out "$dir/x.jpg"
expect_error "--dims" --volume rho="$dir/rho.raw" --dims 16 x 8 --scene "$dir/scene.json" --out "$dir/x.pfm"
expect_error "unknown option" --volume rho="$dir/rho.raw" --dims 16 12 8 --scene "$dir/scene.json" --out "$dir/x.pfm" --bogus
expect_error "NAME=FILE" --volume "$dir/rho.raw" --dims 16 12 8 --scene "$dir/scene.json" --out "$dir/x.pfm"
"$render" --help | grep -q "usage" && pass || fail "--help"

echo "iris-render cli: $passed passed, $failures failed"
[ "$failures" -eq 0 ]
