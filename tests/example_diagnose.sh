#!/usr/bin/env bash
# example_diagnose.sh -- the embedding example examples/diagnose.c finds the heater lag of
# tests/diagnose's input_lag case (tau within 20 % of 150 s), says the residual tracks a
# delayed input column, and writes the model with the effect into another folder: it
# includes the model by a relative path (../models/two_mass.yaml), and it builds there.
set -eu
VTM=${VTM_EXE:?VTM_EXE not set}
EXE=${VTM_EXAMPLE_DIR:?}/diagnose
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/models" "$work/out"
cp "$here/diagnose/two_mass.yaml" "$here/diagnose/two_mass_drive.csv" "$work/models/"
read -r nominal exp < <(python3 - "$VTM" "$work" "$here/diagnose" <<'P'
import sys
sys.path.insert(0, sys.argv[3])
import prove
print(*prove.make_case(sys.argv[1], sys.argv[2], "input_lag", prove.CASES["input_lag"]))
P
)
out=$(cd "$work" && "$EXE" models/two_mass.yaml "$exp" --apply out/with_lag.yaml)
echo "$out"
python3 - "$out" <<'P'
import sys
lines = sys.argv[1].splitlines()
acc = [l.split() for l in lines if l.startswith("accepted")]
assert acc and acc[0][1] == "input_lag" and acc[0][2] == "heater.Q", acc
tau = float(acc[0][5])
assert abs(tau - 150) < 30, tau
assert any("delayed by" in l for l in lines), lines
print("1 passed, 0 failed")
P
grep -qF 'include: [../models/two_mass.yaml]' "$work/out/with_lag.yaml" || { cat "$work/out/with_lag.yaml"; exit 1; }
(cd / && "$VTM" check "$work/out/with_lag.yaml" > /dev/null)
