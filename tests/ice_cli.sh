#!/usr/bin/env bash
# ice_cli.sh -- `vtm run` with an engine (plugin ice): one line per engine after the
# summary with the fuel burnt in kg and MJ (stderr, like the summary; none with --quiet),
# the numbers those of the energy CSV's fuel row and of 0.006 kg/s for 100 s, and the
# traces and energy CSVs the same with and without the line (stdout stays empty).
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; [ -n "${2:-}" ] && sed 's/^/    | /' "$2" | head -20; }

cat > eng.yaml <<'Y'
vtm: 1
name: eng
plugins: [ice]
tables:
  full: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [200, 400]}}
  fuel: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [0, 400]},
         z: {unit: kg/s, values: [[0.001, 0.005], [0.003, 0.015]]}}
components:
  cool: {type: thermal_mass, C: "500 kJ/K", T0: "80 degC"}
  front: {type: engine, speed: "5000 rpm", torque: "200 N*m", full_load: full, fuel_rate: fuel,
          coolant: cool, coolant_fraction: 0.3}
  rear: {type: engine, speed: "5000 rpm", throttle: 0.5, full_load: full, fuel_rate: fuel,
         coolant: cool, coolant_fraction: 0.3, LHV: "43 MJ/kg"}
outputs:
  traces: {file: eng.csv, interval: "10 s", variables: [front.fuel_used, rear.fuel_used]}
  energy: {file: eng_energy.csv}
simulation: {stop: "100 s"}
Y
"$VTM" run eng.yaml > out.txt 2> err.txt || bad "run" err.txt
[ ! -s out.txt ] && ok "nothing on stdout" || bad "stdout" out.txt
cp eng.csv first.csv; cp eng_energy.csv first_energy.csv
python3 - <<'P' && ok "one fuel line per engine, kg and MJ as the energy CSV" || bad "fuel lines" err.txt
import csv, re
lines = [l for l in open("err.txt") if l.startswith("vtm: fuel used by")]
assert len(lines) == 2, lines
rows = {(r[0], r[1]): float(r[2]) for r in csv.reader(open("eng_energy.csv")) if r and not r[0].startswith("#")
        and r[0] != "component"}
# 5000 rpm, 200 N*m: 0.006 kg/s (bilinear); throttle 0.5 of 300 N*m = 150 N*m: 0.005 kg/s
for l, name, kg, lhv in zip(lines, ("front", "rear"), (0.6, 0.5), (42.55e6, 43e6)):
    m = re.match(r"vtm: fuel used by (\w+): (\S+) kg, (\S+) MJ at its LHV$", l.strip())
    assert m and m.group(1) == name, l
    assert abs(float(m.group(2)) - kg) < 1e-6 * kg, (l, kg)
    assert abs(float(m.group(3)) * 1e6 - rows[(name, "fuel")]) < 1e-6 * rows[(name, "fuel")], l
    assert abs(float(m.group(3)) * 1e6 - kg * lhv) < 1e-5 * kg * lhv, l
P
"$VTM" run eng.yaml --quiet > out.txt 2> err.txt || bad "run --quiet" err.txt
[ ! -s err.txt ] && [ ! -s out.txt ] && ok "--quiet prints no fuel line" || bad "--quiet" err.txt
cmp -s eng.csv first.csv && cmp -s eng_energy.csv first_energy.csv \
    && ok "outputs unchanged by the fuel line" || bad "outputs differ"
grep -q '^front,work_out,' eng_energy.csv && ok "energy CSV has work_out" || bad "no work_out row" eng_energy.csv

echo "ice_cli: $pass passed, $fail failed"
[ "$fail" = 0 ]
