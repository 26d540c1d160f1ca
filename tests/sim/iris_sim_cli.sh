#!/bin/bash
# iris-sim from the outside: --help, one clear line and a non-zero exit for bad input, the energy
# CSV with the columns of docs/SIMULATION.md ("Command line and output"), and a run over two ranks.
set -u
sim=$1
mpiexec=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
failures=0 passed=0
pass() { passed=$((passed + 1)); }
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

"$sim" --help > "$dir/help.txt" 2>&1 && grep -q "usage:" "$dir/help.txt" && pass || fail "--help"

# Bad input: exit status non-zero, exactly one line on stderr naming the problem.
bad() {
  local expect=$1; shift
  if "$sim" "$@" > /dev/null 2> "$dir/err.txt"; then fail "accepted: $*"; return; fi
  local lines; lines=$(wc -l < "$dir/err.txt")
  if [ "$lines" -eq 1 ] && grep -q -- "$expect" "$dir/err.txt"; then pass; else fail "$* -> $(cat "$dir/err.txt")"; fi
}
bad "unknown option '--bogus'" --bogus
bad "Courant" --dt 1
bad "is not an integer" -s many
bad "unknown scenario" --scenario plasma
bad "needs a value" --density
bad "moving window needs a non-periodic y" -m
bad "8 ranks, but MPI runs 1" -d 2 2 2
bad "--step-times: cannot write" --step-times "$dir/no/such/folder/t.csv" -g 8 8 8 -s 1

if "$sim" -g 8 8 8 --ppc 1 -s 4 --diag "$dir/e.csv" --diag.period 2 --quiet; then
  head -1 "$dir/e.csv" | grep -q "^step,time_s,energy_E_J,energy_B_J,energy_kinetic_J,energy_total_J" && pass || fail "CSV columns: $(head -1 "$dir/e.csv")"
  [ "$(wc -l < "$dir/e.csv")" -eq 4 ] && pass || fail "CSV rows (steps 0, 2, 4)"
  python3 - "$dir/e.csv" <<'PY' && pass || fail "CSV values"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for r in rows:
    total = float(r["energy_E_J"]) + float(r["energy_B_J"]) + float(r["energy_kinetic_J"])
    assert abs(total - float(r["energy_total_J"])) <= 1e-6 * abs(total), r
    assert float(r["gauss_residual"]) < 1e-5, r
assert [int(r["step"]) for r in rows] == [0, 2, 4]
PY
else
  fail "small run"
fi
"$mpiexec" --oversubscribe -np 2 "$sim" -d 2 1 1 -g 8 8 8 --ppc 1 -s 3 --quiet --step-times "$dir/t.csv" && pass || fail "two ranks"
# --step-times: a header and one row of positive times per step (rank 0 only writes).
python3 - "$dir/t.csv" <<'PY' && pass || fail "--step-times: $(cat "$dir/t.csv")"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert [int(r["step"]) for r in rows] == [1, 2, 3], rows
assert all(float(r["sim_ms"]) > 0 and float(r["plugins_ms"]) >= 0 for r in rows), rows
# The two phases on the device's clock lie within the step.
assert all(0 < float(r["particles_ms"]) + float(r["fields_ms"]) <= float(r["sim_ms"]) * 1.05 + 0.05 for r in rows), rows
PY
# Configurations that cannot be right (absorbers over the whole axis, a source inside one, a window
# that would move before the pulse is in) are one line at start, naming the flags.
bad "--absorber.cells 32: open axis x has 32 cells" --scenario lwfa -g 32 256 32 --absorber.cells 32
bad "-g: open axis x has 12 cells" --scenario lwfa -g 12 256 12
bad "--laser.plane 2: the source must lie between the y absorbers" --scenario lwfa --laser.plane 2
bad "-m: the window would start moving" --scenario lwfa -g 32 128 32 -m
bad "--move-point: must be positive" --scenario lwfa -m --move-point 0
bad "--placement: 'grid'" --placement grid
bad "--output: cannot create the folder" --output /proc/iris-no/such -g 8 8 8 -s 1
# The defaults say what they chose for the grid.
"$sim" --scenario lwfa -g 16 192 16 -m -s 2 2> "$dir/notes.txt" > /dev/null && grep -q "absorber: 4 x 16 x 4 cells" "$dir/notes.txt" &&
  grep -q "moving window: starts when the pulse's peak is" "$dir/notes.txt" && pass || fail "lwfa notes: $(cat "$dir/notes.txt")"
# --output to a folder that does not exist yet: made at start, the run's files in it.
"$sim" -g 8 8 8 --ppc 1 -s 2 --quiet --openPMD.period 2 --output "$dir/made/for/it" && [ -f "$dir/made/for/it/simData_2.h5" ] &&
  pass || fail "--output into a new folder"
"$sim" --scenario lwfa -g 16 192 16 -m --plasma.start 1e-6 --plasma.ramp 0 -s 80 --quiet && pass || fail "lwfa with moving window"

echo "iris-sim cli: $passed passed, $failures failed"
[ "$failures" -eq 0 ]
