#!/usr/bin/env bash
# steady_integral.sh -- a steady experiment (steady: true) of a model with a pure integral
# among its states: an engine (plugin ice) heating a block through a conductor to ambient.
# The engine's fuel_used grows at every operating point for ever; no residual reads it, so
# the steady check leaves it out and the block settles at T = Ta + f LHV m_fuel / G (the
# fuel rate bilinear in the map). Before, every point ran to the settle limit and failed
# naming eng.fuel_used. A measured integral is still required to settle: measuring
# eng.fuel_used is refused as not steady.
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; [ -n "${2:-}" ] && sed 's/^/    | /' "$2" | head -20; }

cat > model.yaml <<'Y'
vtm: 1
name: engine_steady
plugins: [ice]
tables:
  full: {x: {unit: rpm, values: [1000, 3000]}, y: {unit: N*m, values: [500, 500]}}
  fuel:
    x: {unit: rpm, values: [1000, 3000]}
    y: {unit: N*m, values: [0, 500]}
    z: {unit: g/s, values: [[1, 11], [3, 33]]}
inputs:
  op: {file: op.csv, time: {column: t, unit: s},
       columns: {rpm: {column: rpm, unit: rpm}, torque: {column: torque, unit: N*m}}}
components:
  block:   {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  skin:    {type: conductor, a: block, b: ambient, G: "400 W/K"}
  eng: {type: engine, speed: op.rpm, torque: op.torque, full_load: full, fuel_rate: fuel,
        coolant: block, coolant_fraction: 0.25}
simulation: {start: 0, stop: "1000 s"}
Y
printf 't,rpm,torque\n0,2000,250\n1000,2000,250\n' > op.csv
# T = 20 degC + 0.25 * 42.55 MJ/kg * m_fuel / (400 W/K), m_fuel bilinear on the map's square
python3 - <<'P'
def T(rpm, tq):
    u, v = (rpm - 1000) / 2000, tq / 500
    f = (1 - u) * (1 - v) * 1 + (1 - u) * v * 11 + u * (1 - v) * 3 + u * v * 33  # [g/s]
    return 20 + 0.25 * 42.55e6 * f * 1e-3 / 400
with open("points.csv", "w") as out:
    out.write("rpm,torque,T\n")
    for rpm, tq in [(2000, 250), (1500, 100), (2600, 450)]:
        out.write(f"{rpm},{tq},{T(rpm, tq):.9f}\n")
P
cat > steady.yaml <<'Y'
vtm-experiment: 1
name: points
steady: true
data: {file: points.csv}
drive:
  op:
    rpm: {column: rpm, unit: rpm}
    torque: {column: torque, unit: N*m}
measure:
  block.T: {column: T, unit: degC, sigma: "0.1 K"}
Y
if "$VTM" compare model.yaml steady.yaml --format json > out.json 2> err.txt; then
    python3 - <<'P' && ok "steady with a fuel integral: T = Ta + f LHV m_fuel/G at 3 points (1e-4 K)" \
        || bad "steady values" out.json
import json
v = json.load(open("out.json"))["variables"][0]
assert v["n"] == 3 and v["max_abs"] < 1e-4, v
P
else
    bad "steady compare with an engine" err.txt
fi

sed -e 's/  block.T: {column: T, unit: degC, sigma: "0.1 K"}/  eng.fuel_used: {column: T, unit: kg}/' steady.yaml > measured.yaml
"$VTM" compare model.yaml measured.yaml > out.txt 2> err.txt
rc=$?
[ $rc = 3 ] && grep -q "not steady.*eng.fuel_used" err.txt \
    && ok "a measured integral must settle: exit 3 naming eng.fuel_used" || bad "measured integral (exit $rc)" err.txt

echo "$pass passed, $fail failed"
[ $fail = 0 ]
