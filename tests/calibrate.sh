#!/usr/bin/env bash
# calibrate.sh -- vtm calibrate end to end, on "measured" data generated here from the
# closed form of a lumped block (C dT/dt = Q - G (T - Ta), Q constant per run):
#   T(t) = Ta + Q/G + (T0 - Ta - Q/G) exp(-G t / C),  G = 40 W/K, C = 50 kJ/K, Ta = 20 degC
# with seeded Gaussian noise of sigma = 0.05 K (the sigma the experiments declare) and two
# missing samples. The model starts from G = 30 W/K, C = 60 kJ/K.
#   - two experiments fitted at once (heater 2 kW from 20 degC, 800 W from 45 degC), a
#     third held out (3 kW from 30 degC): G, C within 1 % and 4 standard errors of the
#     truth, s2 ~ 1, 600 residuals (2 x 301 rows - 2 missing), rmse after ~ the noise,
#     the holdout's rmse after below 1.3 sigma while before it is > 10 sigma;
#   - --write: the parameter set reproduces the fitted runs (vtm compare on it gives the
#     rmse after of each experiment; vtm run on it equals vtm run MODEL --set the values),
#     from another folder (the include is relative); it refuses to overwrite an input;
#   - a bound that excludes the answer is active (G in 10..35 W/K -> 35, no stderr);
#   - two conductors in parallel: the data see only their sum, named unidentifiable;
#   - steady operating points (steady: true): G from T = Ta + Q/G, C undetermined;
#   - bad command lines are exit 1 (usage) or 2 (a parameter the model lacks or that is
#     not a number; more in tests/bad/calibrate_*.yaml).
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
case $VTM in /*) ;; *) VTM=$PWD/$VTM ;; esac
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; [ -n "${2:-}" ] && sed 's/^/    | /' "$2" | head -20; }
# check NAME PYTHON-EXPRESSION-ON-j (j: the JSON of out.json)
check() {
    if python3 -c "import json,math,sys; j=json.load(open('out.json')); sys.exit(0 if ($2) else 1)"; then
        ok "$1"
    else
        bad "$1: $2" out.json
    fi
}

python3 - <<'EOF'
import math, random
random.seed(20261215)
G, C, Ta = 40.0, 50e3, 20.0
def T(t, Q, T0):
    Tinf = Ta + Q / G
    return Tinf + (T0 - Tinf) * math.exp(-G * t / C)
for name, Q, T0, missing in (("a", 2000.0, 20.0, (7, 130)), ("b", 800.0, 45.0, ()),
                             ("c", 3000.0, 30.0, ())):
    with open(f"meas_{name}.csv", "w") as f:
        f.write("t_s,heater_W,T_C,T0_C\n")
        for i in range(301):
            t = 10.0 * i
            y = T(t, Q, T0) + random.gauss(0.0, 0.05)
            f.write(f"{t:g},{Q:g},{'' if i in missing else f'{y:.5f}'},{T0:g}\n")
    with open(f"exp_{name}.yaml", "w") as f:
        f.write(f"""vtm-experiment: 1
name: run_{name}
data: {{file: meas_{name}.csv, time: {{column: t_s, unit: s}}}}
drive:
  load: {{Q: {{column: heater_W, unit: W}}}}
measure:
  block.T: {{column: T_C, unit: degC, sigma: "0.05 K"}}
initial:
  block.T0: {{column: T0_C, unit: degC}}
""")
EOF
printf 'time,Q_W\n0,2000\n3000,2000\n' > load.csv
cat > model.yaml <<'Y'
vtm: 1
name: calib_block
inputs:
  load: {file: load.csv, time: {column: time, unit: s}, columns: {Q: {column: Q_W, unit: W}}}
components:
  block:   {type: thermal_mass, C: "60 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  heater:  {type: heat_source, node: block, Q: load.Q}
  skin:    {type: conductor, a: block, b: ambient, G: "30 W/K"}
outputs:
  traces: {file: run.csv, interval: "10 s", variables: [{var: block.T, unit: degC}]}
simulation: {start: 0, stop: "3000 s", rtol: 1e-8, atol: 1e-8}
Y

# ---- two experiments fitted, one held out, the parameter set written -------------------
mkdir -p sets
"$VTM" calibrate model.yaml exp_a.yaml exp_b.yaml --param skin.G --param block.C \
    --holdout exp_c.yaml --format json --write sets/fitted.yaml > out.json 2> err.txt
st=$?
[ $st = 0 ] && ok "fit a+b, hold out c (exit 0)" || bad "fit a+b: exit $st" err.txt
check "JSON has the contract's keys" "all(k in j for k in ('params','rmse_before','rmse_after','holdout'))"
check "G within 1 % and 4 stderr of 40 W/K" \
    "(lambda p: abs(p['value']-40)<0.4 and abs(p['value']-40)<4*p['stderr_sigma'] and p['unit']=='W/K')(j['params'][0])"
check "C within 1 % and 4 stderr of 50 kJ/K" \
    "(lambda p: abs(p['value']-5e4)<500 and abs(p['value']-5e4)<4*p['stderr_sigma'] and p['unit']=='J/K')(j['params'][1])"
check "s2 about 1 (the noise is the declared sigma)" "0.7 < j['s2'] < 1.4"
check "stderr = sqrt(s2) stderr_sigma" \
    "all(abs(p['stderr']-math.sqrt(j['s2'])*p['stderr_sigma']) < 1e-9*p['stderr'] for p in j['params'])"
check "600 residuals (2 x 301 rows, 2 missing)" "j['n_residuals'] == 600"
check "rmse after ~ the noise, before > 5 sigma" \
    "0.04 < j['rmse_after'] < 0.06 and j['rmse_before'] > 0.25"
check "holdout run_c: before > 10 sigma, after < 1.3 sigma" \
    "j['holdout'][0]['name']=='run_c' and j['holdout'][0]['rmse_before']>0.5 and j['holdout'][0]['rmse_after']<0.065"
check "per-experiment rmse, holdout flagged" \
    "[e['holdout'] for e in j['experiments']]==[False,False,True] and all(e['rmse_after']<0.065 for e in j['experiments'])"
check "converged, gradient named, nothing unidentifiable" \
    "j['converged'] and j['gradient'] in ('sensitivity','finite_difference','mixed') and j['unidentifiable']==[]"
check "correlation matrix symmetric, unit diagonal" \
    "abs(j['correlation'][0][1]-j['correlation'][1][0])<1e-12 and j['correlation'][0][0]==1"
cp out.json fit.json

# the parameter set: includes ../model.yaml, runs the fitted model
grep -q '^include: \["../model.yaml"\]' sets/fitted.yaml && ok "parameter set includes ../model.yaml" \
    || bad "parameter set include line" sets/fitted.yaml
"$VTM" compare sets/fitted.yaml exp_a.yaml exp_b.yaml --format json > cmp.json 2> err.txt \
    || bad "compare on the parameter set failed" err.txt
if python3 - <<'EOF'
import json, sys
fit, cmp = json.load(open("fit.json")), json.load(open("cmp.json"))
for e, c in zip(fit["experiments"][:2], cmp["experiments"]):
    r = c["variables"][0]["rmse"]
    if abs(r - e["rmse_after"]) > 1e-9 * e["rmse_after"]:
        sys.exit(f"{e['name']}: compare rmse {r} != calibrate rmse_after {e['rmse_after']}")
EOF
then ok "vtm compare on the parameter set gives the fitted rmse of each experiment"
else bad "parameter set does not reproduce the fit"; fi
G=$(python3 -c "import json; print(repr(json.load(open('fit.json'))['params'][0]['value']))")
C=$(python3 -c "import json; print(repr(json.load(open('fit.json'))['params'][1]['value']))")
mkdir -p elsewhere
(cd elsewhere && "$VTM" run ../sets/fitted.yaml --out set_run.csv --quiet) 2> err.txt \
    || bad "vtm run on the parameter set from another folder" err.txt
"$VTM" run model.yaml --set "skin.G=$G" --set "block.C=$C" --out direct_run.csv --quiet 2> err.txt
if cmp -s elsewhere/set_run.csv direct_run.csv; then ok "vtm run on the parameter set = vtm run --set the fitted values"
else bad "vtm run on the parameter set differs from --set the values"; fi

# a set written into the model's own folder includes it by its bare name (the path's common
# part is the whole folder: the count of ../ once read past the folder name's end)
"$VTM" calibrate model.yaml exp_a.yaml --param skin.G --write same_folder.yaml > /dev/null 2> err.txt \
    || bad "--write into the model's folder failed" err.txt
grep -q '^include: \["model.yaml"\]' same_folder.yaml && "$VTM" check same_folder.yaml > /dev/null 2> err.txt \
    && ok "parameter set in the model's folder includes model.yaml and builds" \
    || bad "parameter set in the model's folder" same_folder.yaml

# --write refuses to overwrite an input (the model, an experiment's data)
cp model.yaml model.before
for target in model.yaml meas_a.csv exp_a.yaml load.csv; do
    cp "$target" target.before
    "$VTM" calibrate model.yaml exp_a.yaml --param skin.G --write "$target" > /dev/null 2> err.txt
    st=$?
    if [ $st = 2 ] && cmp -s "$target" target.before && grep -q "refusing to overwrite" err.txt; then
        ok "--write $target refused (exit 2, file unchanged)"
    else bad "--write $target: exit $st" err.txt; fi
done

# ---- an active bound ------------------------------------------------------------------
"$VTM" calibrate model.yaml exp_a.yaml exp_b.yaml --param 'skin.G=10..35 W/K' --param block.C \
    --format json > out.json 2> err.txt || bad "bounded fit failed" err.txt
check "G in 10..35 W/K ends on 35 (at_bound upper, stderr null)" \
    "(lambda p: abs(p['value']-35)<1e-6 and p['at_bound']=='upper' and p['stderr'] is None and p['upper']==35 and p['lower']==10)(j['params'][0])"
check "C still has a standard error" "j['params'][1]['stderr'] > 0"
"$VTM" calibrate model.yaml exp_a.yaml --param 'block.T0=25 degC..' > /dev/null 2> err.txt
st=$?
[ $st = 2 ] && grep -q "outside the bounds" err.txt && ok "a start outside the bounds: exit 2" \
    || bad "start outside bounds: exit $st" err.txt

# ---- two conductors in parallel: only G1 + G2 is seen ----------------------------------
cat > parallel.yaml <<'Y'
vtm: 1
name: parallel
include: [model.yaml]
components:
  skin2: {type: conductor, a: block, b: ambient, G: "5 W/K"}
Y
"$VTM" calibrate parallel.yaml exp_a.yaml exp_b.yaml --param skin.G --param skin2.G --param block.C \
    --format json > out.json 2> err.txt || bad "parallel fit failed" err.txt
check "skin.G + skin2.G = 40 W/K" "abs(j['params'][0]['value']+j['params'][1]['value']-40) < 0.4"
check "skin.G and skin2.G named as one unidentifiable combination, block.C not" \
    "any(set(u['params'])=={'skin.G','skin2.G'} for u in j['unidentifiable']) and j['params'][2]['identifiable'] and not j['params'][0]['identifiable']"
"$VTM" calibrate parallel.yaml exp_a.yaml --param skin.G --param skin2.G > table.txt 2> err.txt
grep -q "the data cannot separate" table.txt && grep -q "skin2.G" table.txt \
    && ok "the table names what the data cannot separate" || bad "table lacks the combination" table.txt

# ---- steady operating points: T = Ta + Q/G at each row, G alone is seen ------------------
python3 - <<'EOF'
with open("points.csv", "w") as f:
    f.write("heat_W,T_C\n")
    for Q in (500.0, 1000.0, 1500.0, 2000.0):
        f.write(f"{Q:g},{20 + Q / 40.0:.6f}\n")
    f.write("2500,\n")
EOF
cat > steady.yaml <<'Y'
vtm-experiment: 1
name: points
steady: true
data: {file: points.csv}
drive:
  load: {Q: {column: heat_W, unit: W}}
measure:
  block.T: {column: T_C, unit: degC, sigma: "0.01 K"}
Y
"$VTM" calibrate model.yaml steady.yaml --param skin.G --format json > out.json 2> err.txt \
    || bad "steady fit failed" err.txt
check "steady points: G = 40 W/K from T = Ta + Q/G (4 points, 1 missing)" \
    "abs(j['params'][0]['value']-40) < 1e-3 and j['n_residuals'] == 4 and j['rmse_after'] < 1e-4"
"$VTM" calibrate model.yaml steady.yaml --param skin.G --param block.C --format json > out.json 2> err.txt \
    || bad "steady fit with C failed" err.txt
check "steady points cannot see the heat capacity: block.C undetermined" \
    "not j['params'][1]['identifiable'] and any('block.C' in u['params'] for u in j['unidentifiable'])"

# ---- the table ------------------------------------------------------------------------
"$VTM" calibrate model.yaml exp_a.yaml --param skin.G --param block.C --holdout exp_c.yaml > table.txt 2> err.txt
grep -q "^skin.G" table.txt && grep -q "holdout" table.txt && grep -q "correlation" table.txt \
    && ok "readable table (parameters, correlation, holdout row)" || bad "table" table.txt

# ---- a property table (library media): exact gradients through its rows ----------------
# A coolant loop on water_glycol_50 (data/media) warmed from 25 to ~60 degC, so its
# temperatures cross table rows, where the algebraic unknowns' sensitivities jump. Before
# sens.c kept those out of IDAS's error test the sensitivity run stalled at t = 6.8 s
# (IDA_TOO_MUCH_WORK) and --gradient sensitivity exited 2. "Measured": the model's own run
# with Gc = 1300 W/K, C_wall = 6 kJ/K plus seeded noise of sigma = 0.05 K; the fit starts
# from 1000 W/K, 4 kJ/K.
cat > table.yaml <<'Y'
vtm: 1
name: table_loop
media:
  coolant: {kind: liquid, library: water_glycol_50}
  air:     {kind: ideal_gas, library: air}
components:
  tank:    {type: volume, medium: coolant, V: "2 L", T0: "25 degC", reference: true, p0: "1.5 bar"}
  jacket:  {type: volume, medium: coolant, V: "8 L", T0: "25 degC", heat: "40 kW", C_wall: "4 kJ/K"}
  radtop:  {type: volume, medium: coolant, V: "3 L", T0: "25 degC"}
  pump:    {type: pump, from: tank, to: jacket, speed: "300 rad/s", R1: 2.0, R2: 0, R3: 2.0e9, efficiency: 0.7}
  hose:    {type: resistance, from: jacket, to: radtop, c2: 3.0e9}
  bypass:  {type: valve, from: radtop, to: tank, c2: 8.0e9, opening: 0.4}
  air_in:  {type: boundary, medium: air, p: "101625 Pa", T: "25 degC"}
  air_out: {type: boundary, medium: air, p: "101325 Pa", T: "25 degC"}
  radiator:
    type: heat_exchanger
    hot:  {from: radtop, to: tank, c2: 5.0e9}
    cold: {from: air_in, to: air_out, c: 75, e: 2}
    Gc: "1000 W/K"
outputs:
  traces: {file: table_run.csv, interval: "10 s", variables: [{var: jacket.T, unit: degC}, {var: radtop.T, unit: degC}]}
simulation: {start: 0, stop: "900 s", rtol: 1e-6, atol: 1e-6}
Y
"$VTM" run table.yaml -q --set radiator.Gc=1300 --set jacket.C_wall=6000 2> err.txt \
    || bad "table media: the truth's run" err.txt
python3 - <<'EOF'
import csv, random
random.seed(20261223)
rows = list(csv.reader(open('table_run.csv')))
with open('table_meas.csv', 'w') as f:
    f.write('t_s,jacket_C,radtop_C\n')
    for r in rows[1:]:
        f.write(f"{r[0]},{float(r[1]) + random.gauss(0, 0.05):.5f},{float(r[2]) + random.gauss(0, 0.05):.5f}\n")
EOF
cat > table_exp.yaml <<'Y'
vtm-experiment: 1
name: warmup
data: {file: table_meas.csv, time: {column: t_s, unit: s}}
measure:
  jacket.T: {column: jacket_C, unit: degC, sigma: "0.05 K"}
  radtop.T: {column: radtop_C, unit: degC, sigma: "0.05 K"}
Y
"$VTM" calibrate table.yaml table_exp.yaml --param radiator.Gc --param jacket.C_wall \
    --gradient sensitivity --format json > out.json 2> err.txt
st=$?
[ $st = 0 ] && ok "table media: fit with sensitivities (exit 0)" || bad "table media: exit $st" err.txt
check "table media: converged on IDAS sensitivities" "j['converged'] and j['gradient'] == 'sensitivity'"
check "table media: Gc, C_wall within 4 stderr of 1300 W/K, 6 kJ/K" \
    "all(abs(p['value'] - v) < 4 * p['stderr'] for p, v in zip(j['params'], (1300.0, 6000.0)))"
check "table media: rmse after ~ the noise" "0.04 < j['rmse_after'] < 0.06"

# ---- bad command lines ----------------------------------------------------------------
run_bad() { # NAME WANT MESSAGE ARGS...
    local name=$1 want=$2 msg=$3
    shift 3
    "$VTM" calibrate "$@" > /dev/null 2> err.txt
    local st=$?
    if [ $st = "$want" ] && grep -qF -- "$msg" err.txt; then ok "$name (exit $st)"
    else bad "$name: exit $st, want $want and '$msg'" err.txt; fi
}
run_bad "unknown parameter, did you mean" 2 "has no parameter 'GG' (did you mean 'G'?)" \
    model.yaml exp_a.yaml --param skin.GG
run_bad "unknown component, did you mean" 2 "no component 'skn' (did you mean 'skin'?)" \
    model.yaml exp_a.yaml --param skn.G
run_bad "a parameter that names a node" 2 "heater.node is not a number" \
    model.yaml exp_a.yaml --param heater.node
run_bad "a parameter written as a reference" 2 "heater.Q is not a constant number" \
    model.yaml exp_a.yaml --param heater.Q
run_bad "not COMP.PARAM" 2 "is not COMPONENT.PARAMETER" model.yaml exp_a.yaml --param G
run_bad "a parameter twice" 2 "named twice" model.yaml exp_a.yaml --param skin.G --param skin.G
run_bad "bounds in the wrong unit" 2 "bound" model.yaml exp_a.yaml --param 'skin.G=10..100 kg'
run_bad "empty bounds" 2 "leave no range" model.yaml exp_a.yaml --param 'skin.G=100..10'
run_bad "no --param" 1 "at least one --param" model.yaml exp_a.yaml
run_bad "no experiment" 1 "a model and at least one experiment" model.yaml --param skin.G
run_bad "unknown option" 1 "is not an option of vtm calibrate" model.yaml exp_a.yaml --param skin.G --bogus
run_bad "bad --format" 1 "--format takes json or text" model.yaml exp_a.yaml --param skin.G --format xml
run_bad "bad --gradient" 1 "--gradient takes" model.yaml exp_a.yaml --param skin.G --gradient magic
run_bad "bad --max-iter" 1 "--max-iter takes" model.yaml exp_a.yaml --param skin.G --max-iter 0

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
