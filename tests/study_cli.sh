#!/usr/bin/env bash
# study_cli.sh -- the study commands (compare, calibrate, diagnose) share one command line
# (cli/study.c):
#   - every option a command's --help lists is one it accepts (not "is not an option");
#   - a bad --set (no '=', an unknown component, a value that is not a quantity) gets the
#     same message and exit status from all three;
#   - vtm diagnose --set: the truth is block.C 20 kJ/K, skin.G 5 W/K and a 3 W/K leak; the
#     model file says skin.G 2 W/K. Without --set the heat_loss found is 6 W/K (5 + 3 - 2);
#     with --set skin.G=5 it is 3 W/K (within 1 %), so every candidate ran with the --set
#     value; the --apply model carries it (skin: {G: 5}) and vtm compare on it finds an
#     rmse < 1e-3 K (the data are the truth's own run: no noise).
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
fail=0 pass=0
ok() { echo "PASS $1"; pass=$((pass + 1)); }
bad() { echo "FAIL $1"; [ -n "${2:-}" ] && [ -f "$2" ] && sed 's/^/    /' "$2" | head -20; fail=$((fail + 1)); }

cat > model.yaml <<'EOF'
vtm: 1
name: set_case
inputs:
  load: {file: drive.csv, time: {column: t, unit: s}, columns: {Q: {column: Q_W, unit: W}}}
components:
  block: {type: thermal_mass, C: "20 kJ/K", T0: "20 degC"}
  amb:   {type: fixed_temperature, T: "20 degC"}
  heat:  {type: heat_source, node: block, Q: load.Q}
  skin:  {type: conductor, a: block, b: amb, G: "2 W/K"}
simulation: {stop: "3000 s"}
outputs:
  traces: {file: run.csv, interval: "20 s", variables: [block.T]}
EOF
sed -e 's/G: "2 W\/K"}/G: "5 W\/K"}\n  leak:  {type: conductor, a: block, b: amb, G: "3 W\/K"}/' \
    -e 's/file: run.csv/file: truth.csv/' model.yaml > truth.yaml
printf 't,Q_W\n0,0\n300,0\n301,200\n1500,200\n1501,50\n3000,50\n' > drive.csv
cat > exp.yaml <<'EOF'
vtm-experiment: 1
data: {file: truth.csv, time: {column: "time [s]", unit: s}}
measure:
  block.T: {column: "block.T [K]", unit: K, sigma: "0.05 K"}
EOF
"$VTM" run truth.yaml --quiet 2> err.txt || bad "truth run" err.txt

# ---- every option in a command's help is accepted -------------------------------------
for cmd in compare calibrate diagnose; do
    n=0
    for o in $("$VTM" "$cmd" --help | grep -oE -- '(^|[ [])--[a-z-]+' | tr -d ' [' | sort -u); do
        "$VTM" "$cmd" >/dev/null 2> err.txt "$o"
        if grep -q 'is not an option' err.txt; then bad "vtm $cmd --help lists $o, which it refuses" err.txt
        else n=$((n + 1)); fi
    done
    [ "$n" -ge 4 ] && ok "vtm $cmd accepts the $n options its --help lists" || bad "vtm $cmd: only $n options in --help"
done

# ---- a bad --set: one message and status from all three --------------------------------
for set in skin.G skn.G=5 skin.G=warm; do
    ref=""
    for cmd in compare calibrate diagnose; do
        extra=""
        [ "$cmd" = calibrate ] && extra="--param skin.G"
        "$VTM" "$cmd" model.yaml exp.yaml $extra --set "$set" > /dev/null 2> err.txt
        got="$? $(head -1 err.txt)"
        [ -z "$ref" ] && ref=$got
        [ "$got" = "$ref" ] || bad "--set $set: vtm $cmd says '$got', vtm compare '$ref'"
    done
    case "$set" in *=*) want=2 ;; *) want=1 ;; esac
    case "$ref" in "$want vtm: --set"*) ok "--set $set: exit $want and '${ref#* }' from all three" ;;
        *) bad "--set $set: '$ref' (want exit $want, vtm: --set ...)" ;; esac
done

# ---- vtm diagnose --set -----------------------------------------------------------------
loss_G() { # the accepted heat_loss's G in the JSON on stdin
    python3 -c 'import json,sys
d = json.load(sys.stdin)
acc = [e for e in d["effects"] if e["accepted"] and e["kind"] == "heat_loss"]
print(acc[0]["params"]["G"] if acc else "none")'
}
G=$("$VTM" diagnose model.yaml exp.yaml --threads 2 --format json 2> err.txt | loss_G)
python3 -c "import sys; sys.exit(abs($G - 6) > 0.06)" 2> /dev/null \
    && ok "diagnose without --set: heat_loss G = $G W/K (5 + 3 - 2)" || bad "diagnose without --set: G = $G" err.txt
mkdir -p out
G=$("$VTM" diagnose model.yaml exp.yaml --threads 2 --set skin.G=5 --apply out/fixed.yaml --format json \
    2> err.txt | loss_G)
python3 -c "import sys; sys.exit(abs($G - 3) > 0.03)" 2> /dev/null \
    && ok "diagnose --set skin.G=5: heat_loss G = $G W/K (the candidates ran with the --set value)" \
    || bad "diagnose --set skin.G=5: G = $G" err.txt
grep -q 'skin: {G: 5}' out/fixed.yaml && ok "--apply writes the --set value" || bad "--apply lacks skin.G" out/fixed.yaml
rmse=$("$VTM" compare out/fixed.yaml exp.yaml --format json 2> err.txt \
    | python3 -c 'import json,sys; print(json.load(sys.stdin)["variables"][0]["rmse"])')
python3 -c "import sys; sys.exit(not $rmse < 1e-3)" 2> /dev/null \
    && ok "vtm compare on the --apply model: rmse $rmse K" || bad "compare on the --apply model: rmse $rmse" err.txt

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
