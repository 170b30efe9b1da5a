#!/usr/bin/env bash
# cli.sh -- the vtm command as a user meets it: exit statuses, FILE:LINE:COLUMN
# errors, a solver failure that keeps its rows and marks the energy partial,
# SIGINT, `vtm types` and `vtm check`, and no leak or memory error on the
# error paths (valgrind, when installed).
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; }
expect() { # expect NAME WANTED_STATUS GOT_STATUS
    if [ "$2" = "$3" ]; then ok "$1 (exit $3)"; else bad "$1: exit $3, want $2"; fi
}

cat > good.yaml <<'Y'
vtm: 1
name: good
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
outputs:
  traces: {file: good.csv, interval: "100 s", variables: [{var: block.T, unit: degC}, skin.Q]}
  energy: {file: good_energy.csv}
simulation: {stop: "1000 s"}
Y
"$VTM" run good.yaml 2> err.txt; expect "run" 0 $?
head -1 good.csv | grep -qx 'time \[s\],block.T \[degC\],skin.Q \[W\]' && ok "trace header" || bad "trace header: $(head -1 good.csv)"
[ "$(wc -l < good.csv)" = 12 ] && ok "11 rows at 100 s" || bad "rows: $(wc -l < good.csv)"
tail -1 good_energy.csv | grep -q '^balance,residual,' && ok "energy balance row" || bad "energy file"
grep -q 'steps, .* Jacobians, .* energy residual' err.txt && ok "summary line" || bad "summary: $(cat err.txt)"
"$VTM" run good.yaml --out other.csv --energy other_energy.csv 2>/dev/null; expect "run with --out" 0 $?
[ -s other.csv ] && [ -s other_energy.csv ] && ok "--out and --energy" || bad "--out/--energy"
"$VTM" run good.yaml --set heater.Q="3 kW" --out set.csv 2>/dev/null; expect "run with --set" 0 $?
python3 - <<'P' && ok "--set changes the answer" || bad "--set"
import csv, math
r = list(csv.reader(open("set.csv")))[-1]
want = 20 + 3000 / 40 * (1 - math.exp(-1000 / 1250))
assert abs(float(r[1]) - want) < 1e-3, (r, want)
P
# --set of a signal written as a lookup (or a reference): a constant for this run
sed 's/Q: "2 kW"/Q: {lookup: ramp, x: time}/' good.yaml > lookup.yaml
printf 'tables:\n  ramp: {x: {unit: s, values: [0, 1000]}, y: {unit: W, values: [0, 4000]}}\n' >> lookup.yaml
"$VTM" run lookup.yaml --set heater.Q="3 kW" --out set_lookup.csv 2> err.txt; expect "--set of a lookup" 0 $?
python3 - <<'P' && ok "--set replaces the lookup by a constant" || bad "--set of a lookup: $(cat err.txt)"
import csv, math
r = list(csv.reader(open("set_lookup.csv")))[-1]
want = 20 + 3000 / 40 * (1 - math.exp(-1000 / 1250))
assert abs(float(r[1]) - want) < 1e-3, (r, want)
P
sed 's/Q: "2 kW"/Q: skin.Q/' good.yaml > reference.yaml
"$VTM" run reference.yaml --set heater.Q="3 kW" --out set_ref.csv 2>/dev/null; expect "--set of a reference" 0 $?
cmp -s set_lookup.csv set_ref.csv && ok "--set of a reference as of a lookup" || bad "--set of a reference"
"$VTM" run lookup.yaml --set heater.Q="3 K" --out x.csv 2> err.txt; expect "--set of a lookup, wrong unit" 2 $?
# the fixed-step method by --set: bdf2 differs from euler at 100 s, a word not a method is refused
"$VTM" run good.yaml --set simulation.step=100 --set simulation.method=bdf2 --out bdf2.csv 2>/dev/null; expect "--set simulation.method=bdf2" 0 $?
"$VTM" run good.yaml --set simulation.step=100 --out euler.csv 2>/dev/null; expect "fixed step, euler" 0 $?
cmp -s bdf2.csv euler.csv && bad "--set simulation.method=bdf2 changes nothing" || ok "--set simulation.method=bdf2 is not euler"
"$VTM" run good.yaml --set simulation.step=100 --set simulation.method=rk4 2> err.txt; expect "--set simulation.method=rk4" 2 $?
grep -q "simulation.method: 'rk4' is not a method (euler or bdf2)" err.txt && ok "method message" || bad "method message: $(cat err.txt)"
sed 's/interval: "100 s"/interval: "300 s"/' good.yaml > offgrid.yaml
"$VTM" run offgrid.yaml --out offgrid.csv 2>/dev/null; expect "run off the output grid" 0 $?
[ "$(cut -d, -f1 offgrid.csv | tr '\n' ' ')" = "time [s] 0 300 600 900 1000 " ] && ok "a row at the stop time" || bad "rows: $(cut -d, -f1 offgrid.csv | tr '\n' ' ')"
"$VTM" check good.yaml > out.txt; expect "check" 0 $?
"$VTM" types > types.txt; expect "types" 0 $?
grep -q '^heat_exchanger:' types.txt && grep -q 'Gc' types.txt && ok "types lists heat_exchanger" || bad "types"
"$VTM" types conductr 2> err.txt; [ $? -ne 0 ] && grep -q "did you mean 'conductor'" err.txt && ok "types suggests" || bad "types suggestion"

# model errors: exit 2 and FILE:LINE:COLUMN
sed 's/type: conductor/type: conductr/' good.yaml > bad_type.yaml
"$VTM" run bad_type.yaml 2> err.txt; expect "unknown type" 2 $?
grep -q "^bad_type.yaml:7:[0-9]*: error: .*conductr.*did you mean 'conductor'" err.txt && ok "unknown type message" || bad "message: $(cat err.txt)"
"$VTM" run no_such_model.yaml 2> err.txt; expect "missing file" 2 $?
"$VTM" frobnicate 2>/dev/null; expect "unknown command" 1 $?

# a solver failure: a gas volume cooled below absolute zero
cat > fails.yaml <<'Y'
vtm: 1
name: fails
media:
  air: {kind: ideal_gas, molar_mass: "28.97 g/mol", cp: "1006 J/(kg*K)"}
inputs:
  cool: {file: cool.csv, time: {column: t, unit: s}, columns: {Q: {column: Q, unit: W}}}
components:
  box: {type: volume, medium: air, V: "0.01 m^3", p0: "1 bar", T0: "20 degC", heat: cool.Q}
  out: {type: boundary, medium: air, p: "1 bar", T: "20 degC"}
  vent: {type: resistance, from: box, to: out, c: 1e9, e: 2}
outputs:
  traces: {file: fails.csv, interval: "1 s", variables: [box.T, box.p]}
  energy: {file: fails_energy.csv}
simulation: {stop: "100 s"}
Y
printf 't,Q\n0,0\n10,0\n11,-2e4\n100,-2e4\n' > cool.csv
"$VTM" run fails.yaml 2> err.txt; expect "solver failure" 3 $?
grep -q 'solver failed at t = [0-9.e+-]* s in component box' err.txt && ok "failure names time and component" || bad "failure message: $(cat err.txt)"
rows=$(($(wc -l < fails.csv) - 1))
[ "$rows" -ge 10 ] && ok "kept $rows rows" || bad "rows kept: $rows"
head -1 fails_energy.csv | grep -q '^# partial' && ok "energy marked partial" || bad "energy not partial"

# SIGINT: stops like a failure, keeps rows
cat > long.yaml <<'Y'
vtm: 1
name: long
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: {lookup: wobble, x: time}}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
tables:
  wobble: {x: {values: [0, 1e9]}, y: {unit: K, values: [280, 380]}}
outputs:
  traces: {file: long.csv, interval: "0.001 s", max_rows: 1e11, variables: [block.T]}
  energy: {file: long_energy.csv}
simulation: {stop: "1e7 s", max_step: "0.5 s"}
Y
"$VTM" run long.yaml 2> err.txt & pid=$!
sleep 1.5
kill -INT $pid
wait $pid; expect "SIGINT" 3 $?
grep -q 'interrupted at t' err.txt && ok "interrupt message" || bad "interrupt: $(cat err.txt)"
[ "$(wc -l < long.csv)" -gt 10 ] && head -1 long_energy.csv | grep -q '^# partial' && ok "interrupt keeps rows and partial energy" || bad "interrupt output"

# no leaks or memory errors on the error and failure paths
case "${VTM_C_FLAGS:-}" in *sanitize*) sanitized=1 ;; *) sanitized=0 ;; esac
if [ $sanitized = 0 ] && command -v valgrind > /dev/null; then
    for m in bad_type.yaml fails.yaml good.yaml; do
        valgrind -q --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
            "$VTM" run "$m" --out vg.csv --energy vg_energy.csv > /dev/null 2> vg.txt
        st=$?
        [ $st -ne 99 ] && ok "valgrind clean: $m" || { bad "valgrind: $m"; cat vg.txt; }
    done
fi
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
