#!/usr/bin/env bash
# model_racecar_cooling.sh -- models/racecar_cooling (seed 001) against the numbers its
# README section documents (made by `python3 models/racecar_cooling/laps.py --study`):
# the energy balance closed in every run; outing 3 (35 degC): lap 1 underated, the
# stabilized laps at 16.8 % derating with the coolant at 110.1 degC and the oil at
# 123.8 degC; outing 1 (25 degC) never derates; radiators -15 % derate 34.7 %, +15 %
# not at all; `vtm run` prints the engine's fuel used (18.68 kg) and runs in seconds.
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
case $VTM in /*) ;; *) VTM=$PWD/$VTM ;; esac
SRC=${VTM_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; [ -n "${2:-}" ] && sed 's/^/    | /' "$2" | head -20; }

# the plain run, as the README says: from the repository root (its speed is measured by
# bench, never asserted here: a sanitizer build or a loaded machine is many times slower)
(cd "$SRC" && "$VTM" run models/racecar_cooling/model.yaml --out "$work/r.csv" \
    --energy "$work/r_energy.csv") 2> "$work/err.txt" && ok "vtm run model.yaml" \
    || bad "vtm run model.yaml" "$work/err.txt"
# 18.6801 kg over the ten laps (README), within 0.05 kg; MJ = kg x 43 MJ/kg
python3 - "$work/err.txt" <<'P' && ok "prints the fuel used (18.68 kg, at 43 MJ/kg)" || bad "fuel line" "$work/err.txt"
import re, sys
m = re.search(r'^vtm: fuel used by eng: (\S+) kg, (\S+) MJ at its LHV$', open(sys.argv[1]).read(), re.M)
kg, MJ = float(m.group(1)), float(m.group(2))
print('  fuel %.4f kg, %.3f MJ' % (kg, MJ))
assert abs(kg - 18.6801) < 0.05 and abs(MJ - 43 * kg) < 1e-4 * MJ
P

python3 - "$VTM" "$SRC" "$work" <<'P' && ok "per-lap numbers as documented" || bad "per-lap numbers"
import os, sys
vtm, src, work = sys.argv[1:4]
sys.dont_write_bytecode = True
sys.path.insert(0, os.path.join(src, 'models/racecar_cooling'))
import laps
fails = []
def near(what, got, want, tol):
    ok = abs(got - want) <= tol
    print('  %-50s %9.3f  want %9.3f +- %g  %s' % (what, got, want, tol, 'ok' if ok else 'FAIL'))
    if not ok:
        fails.append(what)
def run(name):
    L, (res, big), cmd, _ = laps.laps_of(vtm, 'models/racecar_cooling/%s.yaml' % name, [], work)
    near(name + ': energy residual / largest term', abs(res) / big, 0, 1e-6)
    return L
L = run('model')
near('outing 3 lap 1 max derating [%]', L[0]['derate'], 0, 0.05)
for k in (2, 9):
    near('outing 3 lap %d max derating [%%]' % (k + 1), L[k]['derate'], 16.8, 0.5)
near('outing 3 lap 2 max derating [%]', L[1]['derate'], 15.8, 0.5)
near('outing 3 lap 10 max coolant [degC]', L[9]['Tc'], 110.1, 0.3)
near('outing 3 lap 10 max oil [degC]', L[9]['To'], 123.8, 0.3)
near('outing 3 lap 1 mean power [%]', L[0]['power'], 72.9, 0.5)
near('outing 3 lap 10 mean power [%]', L[9]['power'], 65.7, 0.5)
near('outing 3 lap 10 lap time estimate [s]', L[9]['dt_lap'], 1.8, 0.15)
near('outing 3 lap 10 fuel [kg]', L[9]['fuel'], 1.846, 0.005)
near('outing 3 fuel of the 10 laps [kg]', sum(l['fuel'] for l in L), 18.6801, 0.05)
L = run('outing1')
near('outing 1 largest derating of 10 laps [%]', max(l['derate'] for l in L), 0, 0.05)
near('outing 1 lap 10 max coolant [degC]', L[9]['Tc'], 105.2, 0.3)
L = run('radiator_minus15')
near('radiators -15 % lap 10 max derating [%]', L[9]['derate'], 34.7, 1.0)
L = run('radiator_plus15')
near('radiators +15 % largest derating [%]', max(l['derate'] for l in L), 0, 0.05)
sys.exit(1 if fails else 0)
P

echo "model_racecar_cooling: $pass passed, $fail failed"
[ "$fail" = 0 ]
