#!/usr/bin/env bash
# golden.sh -- the shipped models run, and their traces and energy balance match the
# expected files kept in tests/golden/ (regression: a change in the numbers must be
# looked at, and the golden file updated on purpose). Each column is compared to within
# 1e-3 of its largest magnitude; the energy rows to within 1e-3 of the largest row, and
# the balance residual must stay below 1e-6 of it.
set -u
VTM=${VTM_EXE:?}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
pass=0 fail=0
for expected in "$here"/golden/*_energy.csv; do
    name=$(basename "$expected" _energy.csv)
    model="$here/../models/$name.yaml"
    if ! (cd "$work" && "$VTM" run "$model" --out "$name.csv" --energy "${name}_energy.csv" 2> err.txt); then
        fail=$((fail + 1)); echo "FAIL $name: $(tail -1 "$work/err.txt")"; continue
    fi
    if python3 - "$here/golden/$name.csv" "$work/$name.csv" "$expected" "$work/${name}_energy.csv" <<'P'
import csv, sys
def rows(p):
    return [r for r in csv.reader(open(p)) if r and not r[0].startswith("#")]
want, got = rows(sys.argv[1]), rows(sys.argv[2])
assert want[0] == got[0], f"header {got[0]} != {want[0]}"
assert len(want) == len(got), f"{len(got)} rows, want {len(want)}"
for j, head in enumerate(want[0]):
    w = [float(r[j]) for r in want[1:]]
    g = [float(r[j]) for r in got[1:]]
    scale = max(1e-12, max(abs(v) for v in w))
    worst = max(abs(a - b) for a, b in zip(w, g))
    assert worst <= 1e-3 * scale, f"{head}: differs by {worst:.3g} (scale {scale:.3g})"
ew, eg = rows(sys.argv[3]), rows(sys.argv[4])
we = {(r[0], r[1]): float(r[2]) for r in ew[1:]}
ge = {(r[0], r[1]): float(r[2]) for r in eg[1:]}
assert we.keys() == ge.keys(), "energy rows differ"
big = max(abs(v) for k, v in we.items() if k[1] != "residual")
for k in we:
    if k[1] != "residual":
        assert abs(we[k] - ge[k]) <= 1e-3 * big, f"energy {k}: {ge[k]:.6g}, want {we[k]:.6g}"
assert abs(ge[("balance", "residual")]) <= 1e-6 * big, "energy balance does not close"
P
    then pass=$((pass + 1)); echo "PASS $name"
    else fail=$((fail + 1)); echo "FAIL $name"
    fi
done
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
