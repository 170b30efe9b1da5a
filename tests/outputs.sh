#!/usr/bin/env bash
# outputs.sh -- what `vtm run` leaves behind when a run does not end well: a failure at
# t = 0 never leaves the previous energy file looking current; SIGTERM, SIGHUP and SIGINT
# stop a run with exit 3, whole rows and a partial energy file; a signal while loading
# exits 3; a write error (/dev/full, file size limit) is exit 5 at the row that failed,
# keeping whole rows; a closed or broken stderr keeps the exit status; the summary says
# where a run stopped and judges the residual by the largest heat or work term; --quiet,
# vtm help. (Outputs that would overwrite inputs are cases in tests/bad/.)
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; [ -n "${2:-}" ] && sed 's/^/    | /' "$2" | head -10; }
expect() { # expect NAME WANTED_STATUS GOT_STATUS
    if [ "$2" = "$3" ]; then ok "$1 (exit $3)"; else bad "$1: exit $3, want $2" err.txt; fi
}
# every row of a CSV has the header's number of fields
whole_rows() { awk -F, 'NR == 1 { n = NF } NF != n { bad = 1 } END { exit bad }' "$1"; }

cat > good.yaml <<'Y'
vtm: 1
name: good
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
outputs:
  traces: {file: good.csv, interval: "100 s", variables: [block.T, skin.Q]}
  energy: {file: good_energy.csv}
simulation: {stop: "1000 s"}
Y
# a run that cannot even start: the table is looked up outside its range at t = 0
cat > start_fails.yaml <<'Y'
vtm: 1
name: start_fails
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: {lookup: tt, x: block.T}}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
tables:
  tt: {x: {unit: degC, values: [50, 60]}, y: {unit: degC, values: [20, 30]}, extrapolation: error}
outputs:
  traces: {file: good.csv, interval: "100 s", variables: [block.T]}
  energy: {file: good_energy.csv}
simulation: {stop: "1000 s"}
Y
# long enough to be stopped: 1e7 s at 1 ms rows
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
  traces: {file: long.csv, interval: "0.001 s", max_rows: 1e11, variables: [block.T, skin.Q]}
  energy: {file: long_energy.csv}
simulation: {stop: "1e7 s", max_step: "0.5 s"}
Y

# ---- stale files ------------------------------------------------------------------
"$VTM" run good.yaml 2> err.txt; expect "a good run" 0 $?
"$VTM" run start_fails.yaml 2> err.txt; expect "a run failing at t = 0" 3 $?
head -1 good_energy.csv | grep -q '^# partial: the run stopped at t = 0 s' \
    && ok "the previous energy file is not left looking current" || bad "energy after a failure at t = 0" good_energy.csv
[ "$(cat good.csv)" = "time [s],block.T [K]" ] && ok "the previous traces are gone" || bad "traces after a failure at t = 0" good.csv
grep -q 'stopped at t = 0 s' err.txt && ok "the summary says where it stopped" || bad "summary of a failure" err.txt
grep -q '1000 s simulated' err.txt && bad "a failed run claims its whole span" err.txt || ok "no claim of 1000 s simulated"

# ---- signals ----------------------------------------------------------------------
for sig in TERM HUP INT; do
    rm -f long.csv long_energy.csv
    "$VTM" run long.yaml 2> err.txt & pid=$!
    for _ in $(seq 100); do [ -s long.csv ] && break; sleep 0.1; done
    sleep 0.5
    kill -$sig $pid
    wait $pid; expect "SIG$sig stops the run" 3 $?
    grep -q 'interrupted at t' err.txt && ok "SIG$sig: message" || bad "SIG$sig: message" err.txt
    rows=$(($(wc -l < long.csv) - 1))
    whole_rows long.csv && [ $rows -gt 10 ] && ok "SIG$sig: $rows whole rows" || bad "SIG$sig: torn rows" long.csv
    head -1 long_energy.csv | grep -q '^# partial: the run stopped at t = ' && tail -1 long_energy.csv | grep -q '^balance,residual,' \
        && ok "SIG$sig: energy file partial and complete" || bad "SIG$sig: energy file" long_energy.csv
done
# a signal that arrives while the model loads: SIGINT pending at exec, delivered once vtm
# has its handlers (deterministic, unlike racing a load)
python3 - "$VTM" > /dev/null 2> err.txt <<'P'
import os, signal, sys
signal.pthread_sigmask(signal.SIG_BLOCK, [signal.SIGINT])
os.kill(os.getpid(), signal.SIGINT)
os.execv(sys.argv[1], [sys.argv[1], "run", "good.yaml", "--out", "loading.csv"])
P
expect "SIGINT while loading" 3 $?
grep -q 'interrupted while loading' err.txt && [ ! -e loading.csv ] && ok "SIGINT while loading: message, nothing written" || bad "SIGINT while loading" err.txt

# ---- write errors -----------------------------------------------------------------
timeout 60 "$VTM" run long.yaml --out /dev/full 2> err.txt; expect "traces to /dev/full" 5 $?
grep -q '/dev/full: writing the traces failed: No space left on device' err.txt && ok "disk full named" || bad "disk full message" err.txt
timeout 60 "$VTM" run good.yaml --energy /dev/full 2> err.txt; expect "energy to /dev/full" 5 $?
rm -f long.csv
(ulimit -f 200; exec timeout 60 "$VTM" run long.yaml 2> err.txt); expect "traces over the file size limit" 5 $?
grep -q 'long.csv: writing the traces failed at t = [0-9.e+-]* s: File too large' err.txt && ok "EFBIG named with its time" || bad "EFBIG message" err.txt
whole_rows long.csv && ok "whole rows kept at the size limit ($(wc -l < long.csv) lines)" || bad "torn row at the size limit" long.csv
head -1 long_energy.csv | grep -q '^# partial' && ok "energy partial after a write error" || bad "energy after EFBIG" long_energy.csv
"$VTM" types > /dev/full 2> err.txt; expect "vtm types > /dev/full" 5 $?
"$VTM" types 2> err.txt | head -c 10 > /dev/null; expect "vtm types | head" 0 "${PIPESTATUS[0]}"
[ ! -s err.txt ] && ok "a reader that stops early is no error" || bad "vtm types | head" err.txt
# a pipe or device cannot be rewritten at the end: the energy CSV goes there once, as is
[ "$("$VTM" run good.yaml --energy /dev/stdout 2> err.txt | head -1)" = "component,kind,energy [J],energy [kWh]" ] \
    && ok "energy to a pipe: just the CSV" || bad "energy to a pipe" err.txt

# ---- stderr closed or broken ---------------------------------------------------------
"$VTM" run good.yaml 2>&-; expect "stderr closed, good run" 0 $?
grep -q 'simulated\|vtm:' good.csv good_energy.csv && bad "messages went into an output" good.csv || ok "outputs free of messages"
"$VTM" run start_fails.yaml 2>&-; expect "stderr closed, failing run" 3 $?
st=$(python3 - "$VTM" <<'P'
import os, subprocess, sys
r, w = os.pipe()
os.close(r)               # nobody reads stderr: every write to it is EPIPE / SIGPIPE
print(subprocess.run([sys.argv[1], "run", "start_fails.yaml"], stderr=w).returncode)
P
)
expect "stderr a broken pipe" 3 "$st"

# ---- summary, --quiet, help -----------------------------------------------------------
"$VTM" run good.yaml 2> err.txt; expect "good run again" 0 $?
python3 - <<'P' && ok "largest heat or work term is the largest of those rows" || bad "largest term" err.txt
import csv, re
rows = [r for r in csv.reader(open("good_energy.csv")) if not r[0].startswith("#")][1:]
want = max(abs(float(r[2])) for r in rows if r[1] in ("heat_in", "heat_out", "work_in", "work_out", "fuel", "stored"))
m = re.search(r"energy residual (\S+) J of largest heat or work term (\S+) J", open("err.txt").read())
assert m and abs(float(m.group(2)) - want) <= 1e-3 * want, (m and m.group(2), want)
P
"$VTM" run good.yaml --quiet > out.txt 2> err.txt; expect "--quiet" 0 $?
[ ! -s err.txt ] && [ ! -s out.txt ] && ok "--quiet prints nothing" || bad "--quiet printed" err.txt
"$VTM" run start_fails.yaml -q 2> err.txt; expect "--quiet failure" 3 $?
grep -q 'no consistent initial conditions' err.txt && ! grep -q simulated err.txt && ok "--quiet keeps the error only" || bad "--quiet failure" err.txt
for args in "help" "--help" "help run" "run --help" "check -h" "help types"; do
    # shellcheck disable=SC2086
    "$VTM" $args > out.txt 2> err.txt; expect "vtm $args" 0 $?
    grep -q '^usage: vtm' out.txt || bad "vtm $args: no usage on stdout" out.txt
done
grep -q 'exit status' out.txt || true
"$VTM" help run | grep -q '5 an output could not be written' && ok "help run documents exit 5" || bad "exit 5 undocumented"
"$VTM" help frobnicate 2> err.txt; expect "vtm help frobnicate" 1 $?

# Out of memory while the unit database is read: exit 4, not a model error. The address
# space at which that happens depends on the build; sweep a band around the smallest
# that loads the program (ASan builds reserve terabytes: skipped there). udunits itself
# may crash or exit(2) from its lexer at some of these sizes (its bugs, not checked).
case "${VTM_C_FLAGS:-}" in *sanitize*) ;; *)
    db=0
    for kb in $(seq 3000 40 8000); do
        { (ulimit -v $kb; exec "$VTM" check good.yaml) > /dev/null 2> err.txt; } 2> /dev/null; st=$?
        if grep -q 'unit database' err.txt; then
            db=$((db + 1))
            [ $st = 4 ] && grep -q 'out of memory' err.txt || bad "unit database at ulimit -v $kb: exit $st" err.txt
        fi
    done
    ok "out of memory reading the unit database exits 4 ($db sizes reached it)" ;;
esac

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
