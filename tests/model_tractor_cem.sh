#!/usr/bin/env bash
# model_tractor_cem.sh -- models/tractor_cem (seed 002, the tractor thesis) against the numbers
# docs/tractor_cem.md documents (made by scripts/tractor_cem_table):
#   - the transcribed tests (data/measured/tractor_cem/) average to the thesis's own "Average
#     Test Data" of Tables 18, 20, 22 (to their printed digits; two known exceptions: Table 20's
#     axle torque, 29.83 printed, 30.00 the mean of Table 19, and Table 22's intake manifold,
#     59.18 printed, 59.17 the mean of Table 21);
#   - the derived tables are what scripts/tractor_cem_tables writes, and Table 9 is Table 8 by
#     the thesis's eqs. 8-10;
#   - `vtm run models/tractor_cem/model.yaml` runs from the repository root in seconds, closes its
#     energy balance, and ends with the toptank held at Table 5's target by the fan's PI;
#   - `vtm compare models/tractor_cem/calibrated.yaml` on the three tests gives every quantity's
#     percentage error within 0.1 percentage points of the documented one (PTO and AXLE fitted,
#     wind tunnel predicted), so a model change that moves any of them fails here.
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
case $VTM in /*) ;; *) VTM=$PWD/$VTM ;; esac
SRC=${VTM_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
if ! "$VTM" help compare >/dev/null 2>&1; then
    echo "SKIP: this vtm has no compare command"
    exit 0
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
pass=0 fail=0
ok() { pass=$((pass + 1)); echo "PASS $1"; }
bad() { fail=$((fail + 1)); echo "FAIL $1"; [ -n "${2:-}" ] && sed 's/^/    | /' "$2" | head -20; }
M=models/tractor_cem

# 1. the transcriptions against the thesis's own averages
python3 - "$SRC" > "$work/avg.txt" 2>&1 <<'P' && ok "Tables 17, 19, 21 average to Tables 18, 20, 22's test data" || bad "averages" "$work/avg.txt"
import csv, sys, os
root = sys.argv[1]
d = os.path.join(root, 'data/measured/tractor_cem')
rows = lambda f: list(csv.DictReader(l for l in open(os.path.join(d, f)) if not l.startswith('#')))
th = {(r['test'], r['quantity']): r['test_avg'] for r in rows('thesis_errors.csv')}   # as printed
col = {'toptank': 'toptank_C', 'manifold': 'manifold_C', 'oc_in': 'oc_in_C', 'oc_out': 'oc_out_C',
       'fc_in': 'fc_in_C', 'fc_out': 'fc_out_C', 'fan': 'fan_rpm', 'pto_torque': 'pto_torque_Nm',
       'axle_torque': 'axle_torque_kNm', 'engine_speed': 'engine_rpm'}
files = {'pto': 'pto_test.csv', 'axle': 'axle_test.csv', 'wind_tunnel': 'wind_tunnel_test.csv'}
bad = 0
for (test, q), text in sorted(th.items()):
    r = rows(files[test])
    m = sum(float(x[col[q]]) for x in r) / len(r)
    v = float(text)
    digits = len(text.split('.')[1]) if '.' in text else 0
    tol = 0.5 * 10 ** -digits + 0.006      # printed digits, and the thesis's own rounding
    good = abs(m - v) <= tol
    # the thesis's two averages that are not its readings' (documented in thesis_errors.csv)
    if (test, q) == ('axle', 'axle_torque'):
        good = abs(m - 30.0033) < 0.001 and v == 29.83
    if (test, q) == ('wind_tunnel', 'manifold'):
        good = abs(m - 59.1667) < 0.001 and v == 59.18
    print('%-12s %-12s mean %.4f  thesis %g  %s' % (test, q, m, v, 'ok' if good else 'MISMATCH'))
    bad += not good
sys.exit(1 if bad else 0)
P

# 2. the derived tables
(cd "$SRC" && python3 scripts/tractor_cem_tables --check) > "$work/tab.txt" 2>&1 \
    && ok "derived tables up to date, Table 9 = Table 8 by eqs. 8-10" || bad "tables" "$work/tab.txt"

# 3. the plain run: energy closed, toptank at its target (its speed is bench's business,
# never asserted here: a sanitizer build or a loaded machine is many times slower)
(cd "$SRC" && "$VTM" run $M/model.yaml --out "$work/r.csv" --energy "$work/e.csv") 2> "$work/err.txt" \
    || bad "vtm run $M/model.yaml" "$work/err.txt"
python3 - "$work/e.csv" "$work/r.csv" > "$work/bal.txt" 2>&1 <<'P' && ok "energy balance closed, toptank at Table 5's target" || bad "balance or toptank" "$work/bal.txt"
import csv, sys
e = [r for r in csv.reader(l for l in open(sys.argv[1]) if not l.startswith('#'))][1:]
res = [float(r[2]) for r in e if r[0] == 'balance'][0]
big = max(abs(float(r[2])) for r in e if r[1] in ('heat_in', 'heat_out', 'work_in', 'stored'))
print('residual %.3g J of %.3g J' % (res, big))
assert abs(res) < 1e-6 * big
t = list(csv.reader(open(sys.argv[2])))
last = dict(zip(t[0], t[-1]))
# Table 5 at the last reading's 2198 rpm: 98 + (97 - 98) (2198 - 2100) / 100 = 97.02 degC
tt, rpm = float(last['top_tank.T [degC]']), float(last['test.rpm [rpm]'])
target = 98 - (rpm - 2100) / 100
print('toptank %.4f degC, target %.4f degC at %.1f rpm' % (tt, target, rpm))
assert abs(rpm - 2198) < 1e-6 and abs(tt - target) < 0.01
P

# 4. the documented errors (docs/tractor_cem.md, "ours, calibrated"), 0.1 percentage points
(cd "$SRC" && "$VTM" compare $M/calibrated.yaml $M/pto.yaml $M/axle.yaml $M/wind_tunnel.yaml \
    --format json) > "$work/c.json" 2> "$work/cerr.txt" || bad "vtm compare calibrated.yaml" "$work/cerr.txt"
python3 - "$work/c.json" > "$work/cmp.txt" 2>&1 <<'P' && ok "percentage errors as documented (+-0.1)" || bad "percentage errors" "$work/cmp.txt"
import json, sys
doc = {  # test -> variable -> documented % error after calibration (docs/tractor_cem.md)
    'pto': {'top_tank.T': 0.12, 'manifold.y': -1.30, 'oil_cooler_in.T': -0.97, 'oil_cooler_out.T': 0.54, 'fuel_return.T': -0.13, 'fuel_cooler_out.T': 0.49, 'fan.y': -0.75, 'pto_torque.y': 1.04},
    'axle': {'top_tank.T': 0.29, 'manifold.y': 1.48, 'oil_cooler_in.T': -0.08, 'oil_cooler_out.T': 1.57, 'fuel_return.T': -0.47, 'fuel_cooler_out.T': 0.28, 'fan.y': 0.76, 'axle_torque.y': -0.61},
    'wind_tunnel': {'top_tank.T': 2.90, 'manifold.y': -2.37, 'oil_cooler_in.T': -2.65, 'oil_cooler_out.T': -2.64, 'fuel_return.T': 6.65, 'fuel_cooler_out.T': -1.84, 'fan.y': 0.83},
}
got = {e['name']: {v['name']: v for v in e['variables']} for e in json.load(open(sys.argv[1]))['experiments']}
bad = 0
for test, q in doc.items():
    for var, pct in q.items():
        v = got[test][var]
        good = v['n'] == 6 and v['n_missing'] == 0 and abs(v['pct_of_mean'] - pct) <= 0.1
        print('%-12s %-18s %+7.3f %% (documented %+.2f) %s' % (test, var, v['pct_of_mean'], pct, 'ok' if good else 'DIFFERS'))
        bad += not good
sys.exit(1 if bad else 0)
P

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
