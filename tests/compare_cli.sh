#!/usr/bin/env bash
# compare_cli.sh -- `vtm compare` end to end: the JSON (one object, n and n_missing,
# no bare NaN), the text table, --out CSV (header, one row per data row, empty cells for
# missing samples), --plot through gnuplot (svg and png; without gnuplot: exit 1 after the
# statistics, with a message to install it), and the embedding example examples/compare.
set -eu
VTM=${VTM_EXE:?}
EX=${VTM_EXAMPLE_DIR:?}/compare
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
cat > model.yaml <<'M'
vtm: 1
name: heatup
inputs:
  load: {file: load.csv, time: {column: time, unit: s}, columns: {Q: {column: Q_W, unit: W}}}
components:
  block:   {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  heater:  {type: heat_source, node: block, Q: load.Q}
  skin:    {type: conductor, a: block, b: ambient, G: "40 W/K"}
simulation: {stop: "5000 s", rtol: 1e-9, atol: 1e-9}
M
printf 'time,Q_W\n0,2000\n10000,2000\n' > load.csv
# T = 95 + (30 - 95) exp(-t/1250) degC, every 10 s; rows 5, 15, ... without a T value
python3 - <<'P'
import math
with open("data.csv", "w") as f:
    f.write("t_s,heater_W,T_C\n")
    for i in range(501):
        t = 10 * i
        T = 95 + (30 - 95) * math.exp(-t / 1250)
        f.write(f"{t},3000,{'' if i % 10 == 5 else round(T + 0.1 * math.sin(i), 6)}\n")
P
cat > exp.yaml <<'E'
vtm-experiment: 1
data: {file: data.csv, time: {column: t_s, unit: s}}
drive:
  load: {Q: {column: heater_W, unit: W}}
measure:
  block.T: {column: T_C, unit: degC, sigma: "0.2 degC"}
initial:
  block.T0: {column: T_C, unit: degC}
E
"$VTM" compare model.yaml exp.yaml --format json > out.json
python3 - <<'P'
import json, math
o = json.load(open("out.json"))
e = o["experiments"][0]
assert e["name"] == "exp", e["name"]            # the file's stem
v = e["variables"][0]
assert v["name"] == "block.T" and v["unit"] == "K", v
assert v["n"] == 451 and v["n_missing"] == 50, v  # 501 rows, 50 empty
# the residual is -0.1 sin(i) at the rows counted
r = [-0.1 * math.sin(i) for i in range(501) if i % 10 != 5]
rmse = math.sqrt(sum(x * x for x in r) / len(r))
assert abs(v["rmse"] - rmse) < 1e-4, (v["rmse"], rmse)
assert o["variables"][0]["n"] == 451
print("json ok: rmse", v["rmse"], "want", rmse)
P
"$VTM" compare model.yaml exp.yaml exp.yaml > table.txt
grep -q "^experiment  *variable  *unit  *n  *missing  *rmse  *max_abs  *mean  *% of mean" table.txt
grep -q "^(all)  *block.T  *K  *902  *100 " table.txt
"$VTM" compare model.yaml exp.yaml --out series.csv --format json > /dev/null
head -1 series.csv | grep -qx 'experiment,time \[s\],block.T simulated \[degC\],block.T measured \[degC\],block.T residual \[K\]'
[ "$(wc -l < series.csv)" = 502 ]
grep -q '^exp,50,[0-9.e+-]*,,$' series.csv      # row 5: missing, its cells empty
if command -v gnuplot > /dev/null; then
    "$VTM" compare model.yaml exp.yaml --plot p.svg > /dev/null
    grep -q '<svg' p.svg
    "$VTM" compare model.yaml exp.yaml --plot p.png > /dev/null
    head -c 8 p.png | od -c | grep -q 'P   N   G'
    echo "plots ok"
fi
# no gnuplot on PATH: the statistics, then exit 1 saying how to install it
st=0
PATH=/nonexistent "$VTM" compare model.yaml exp.yaml --format json --plot q.svg > nog.json 2> nog.err || st=$?
[ "$st" = 1 ]
grep -q "gnuplot-nox" nog.err
python3 -c 'import json; json.load(open("nog.json"))'
# the embedding example: the same numbers, then with G = 45 W/K a larger error
"$EX" model.yaml exp.yaml --set skin.G=45 > ex.txt
cat ex.txt
grep -q "^exp  *block.T  *n   451 missing  50" ex.txt
grep -q "^with skin.G=45:" ex.txt
echo "1 passed, 0 failed"
