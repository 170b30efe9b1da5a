#!/usr/bin/env bash
# fixed_accuracy.sh -- scripts/fixed_accuracy measures the fixed-step solver's error, not
# the adaptive solver's: passenger_car's table showed 0.039 K at 1 ms and 10 ms alike,
# which was IDAS's own error at the model's rtol 1e-5 (the script compared against the
# model as written). Here the same on a decay C T' = -G (T - Ta), tau 1250 s, written
# with rtol 1e-4: IDAS as written is 2.4e-4 K off, more than implicit Euler at 10 ms
# (6.4e-5 K). Against the script's reference (IDAS at 1e-11), the errors must shrink
# with the step at the methods' orders (euler 1, bdf2 2), the reference's own error
# (IDAS at 10x its tolerance) must lie far below them, and the model as written must
# show its own error.
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
SCRIPT=$(cd "$(dirname "$0")/.." && pwd)/scripts/fixed_accuracy
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; [ -n "${2:-}" ] && sed 's/^/    | /' "$2" | head -20; }

cat > decay.yaml <<'Y'
vtm: 1
name: decay
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "80 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
outputs:
  traces: {file: decay.csv, interval: "10 s", variables: [{var: block.T, unit: degC}]}
simulation: {stop: "500 s", rtol: 1e-4, atol: 1e-4}
Y

python3 "$SCRIPT" --vtm "$VTM" --steps "100 ms,10 ms" --methods euler "$work/decay.yaml" > euler.md 2> err.txt
[ $? = 0 ] && ok "fixed_accuracy euler runs" || bad "fixed_accuracy euler" err.txt
python3 "$SCRIPT" --vtm "$VTM" --steps "2 s,200 ms" --methods bdf2 "$work/decay.yaml" > bdf2.md 2> err.txt
[ $? = 0 ] && ok "fixed_accuracy bdf2 runs" || bad "fixed_accuracy bdf2" err.txt

# columns: | model | span | solver | steps | it | refact | not conv | us/step | max | RMS | order | worst | energy |
row() { grep -F "| $2 |" "$1" | head -1 | awk -F'|' -v c="$3" '{gsub(/ /, "", $c); print $c}'; }
check() { # check NAME EXPRESSION (python)
    if python3 -c "import sys; sys.exit(0 if ($2) else 1)"; then ok "$1"; else bad "$1: $2"; fi
}
ew=$(row euler.md "IDAS as written" 10); g=$(row euler.md "IDAS rtol 1e-10" 10)
e1=$(row euler.md "fixed euler 100 ms" 10); e2=$(row euler.md "fixed euler 10 ms" 10)
p=$(row euler.md "fixed euler 10 ms" 12)
b1=$(row bdf2.md "fixed bdf2 2 s" 10); b2=$(row bdf2.md "fixed bdf2 200 ms" 10)
q=$(row bdf2.md "fixed bdf2 200 ms" 12)
echo "as written $ew K, reference's own error $g K; euler $e1 -> $e2 K (order $p); bdf2 $b1 -> $b2 K (order $q)"
check "euler's error at 100 ms and 10 ms: first order" "0.95 < $p < 1.05"
check "bdf2's error at 2 s and 200 ms: second order" "1.9 < $q < 2.1"
# implicit Euler's global error on the decay: t h/(2 tau^2) (T0 - Ta) e^(-t/tau), largest at
# t = tau (1250 s > stop: at 500 s), 6.43e-5 K at 10 ms
check "euler 10 ms within 3 % of t h/(2 tau^2) dT0 exp(-t/tau)" \
      "abs($e2 - 500 * 0.01 / (2 * 1250**2) * 60 * 2.718281828**(-0.4)) < 0.03 * $e2"
check "the reference's own error far below the fixed step's" "$g < 0.01 * $e2 and $g < 0.1 * $b2"
check "the model as written carries its own error (above euler at 10 ms)" "$ew > 2 * $e2"

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
