#!/usr/bin/env bash
# model_truck_cooling.sh -- the truck cooling study of models/truck_cooling/ (seed 000):
# the documented command `scripts/truck_cooling_study` must reproduce the README's table
# (README.md, "### truck_cooling") within the tolerances below, close every run's energy
# balance, keep the ranking the study reports, and give seed 000's inverse-square law of the
# coolant temperature against the air flow. About 20 s (eight runs of ~2 h of road, two at a time, and ten short ones).
set -eu
VTM=${VTM_EXE:?VTM_EXE not set}
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
out=$(python3 scripts/truck_cooling_study --vtm "$VTM" --json)
python3 - "$out" <<'P'
import json, sys
d = json.loads(sys.argv[1])
runs = {(r['road'], r['variant']): r for r in d['runs']}
# The README's table: fuel [kg], fan and pump shaft work [kWh] per road and variant.
# Tolerances: fuel 0.3 % (a change of one fan or pump parameter by 10 % moves the fuel by
# more than the 0.4 % electric-mechanical gap only when it matters, so 0.3 % keeps that
# gap meaningful); fan and pump work 2 %.
DOC = {
    ('NREL2VAIL', 'mechanical'):                 (82.36, 3.35, 1.61),
    ('NREL2VAIL', 'electric'):                   (82.83, 3.81, 1.81),
    ('NREL2VAIL', 'electric, loss-free drive'):  (82.26, 3.71, 1.80),
    ('VAIL2NREL', 'mechanical'):                 (55.92, 2.43, 1.40),
    ('VAIL2NREL', 'electric'):                   (56.23, 2.92, 1.54),
    ('VAIL2NREL', 'electric, loss-free drive'):  (55.84, 2.86, 1.54),
    ('NREL2VAIL, forward', 'mechanical'):        (79.40, 2.02, 1.11),
    ('NREL2VAIL, forward', 'electric'):          (79.80, 2.19, 1.65),
}
K = 1 / 0.595          # electric.yaml: pump_load.k = fan_load.k = 1/(0.70 x 0.85)
for key, (fuel, fan, pump) in DOC.items():
    r = runs[key]
    name = '%s, %s' % key
    assert r['residual_rel'] < 5e-5, (name, 'energy residual', r['residual_rel'])   # rtol 1e-4: 7e-6 at most
    assert abs(r['fuel_kg'] / fuel - 1) < 0.003, (name, 'fuel', r['fuel_kg'], fuel)
    assert abs(r['fan_kWh'] / fan - 1) < 0.02, (name, 'fan', r['fan_kWh'], fan)
    assert abs(r['pump_kWh'] / pump - 1) < 0.02, (name, 'pump', r['pump_kWh'], pump)
    assert 139.0 < r['km'] < 140.5, (name, 'distance', r['km'])     # the 139.7 km road
    assert r['T_max_degC'] < 102.0, (name, 'coolant', r['T_max_degC'])      # the retarder derates from 95
    if key[1] == 'electric':
        # the electric drive's losses are exactly (1/eta - 1) of the fan and pump work
        want = (K - 1) * (r['fan_kWh'] + r['pump_kWh'])
        assert abs(r['drive_loss_kWh'] / want - 1) < 1e-3, (name, 'drive loss', r['drive_loss_kWh'], want)
    elif key[1] == 'mechanical':
        # the viscous clutch's slip heat: positive, less than the fan's work
        assert 0 < r['drive_loss_kWh'] < r['fan_kWh'], (name, 'slip', r['drive_loss_kWh'])
    else:
        assert abs(r['drive_loss_kWh']) < 1e-6, (name, 'loss-free drive', r['drive_loss_kWh'])
    print('PASS %s: fuel %.2f kg (doc %.2f), fan %.2f kWh, pump %.2f kWh, saving %+.2f %%, residual %.1e'
          % (name, r['fuel_kg'], fuel, r['fan_kWh'], r['pump_kWh'], r['saving_pct'], r['residual_rel']))
for road in ('NREL2VAIL', 'VAIL2NREL'):
    mech, el, free = (runs[(road, v)] for v in ('mechanical', 'electric', 'electric, loss-free drive'))
    # the ranking the study reports: the electric drive with its alternator costs fuel, the
    # same control with a loss-free drive saves a little; the climb uses more than the return
    assert free['fuel_kg'] < mech['fuel_kg'] < el['fuel_kg'], (road, 'ranking')
    assert 0.80 < d['break_even_eta'][road] < 0.90, (road, 'break-even', d['break_even_eta'][road])
    print('PASS %s ranking: loss-free %.2f < mechanical %.2f < electric %.2f kg; break-even eta %.3f'
          % (road, free['fuel_kg'], mech['fuel_kg'], el['fuel_kg'], d['break_even_eta'][road]))
assert runs[('NREL2VAIL', 'mechanical')]['fuel_kg'] > runs[('VAIL2NREL', 'mechanical')]['fuel_kg']
# the forward truck (plugins/vehicle): the same ranking, and with the electric drive's larger
# load at full throttle on the climbs the truck takes longer to the end of the road
fm, fe = runs[('NREL2VAIL, forward', 'mechanical')], runs[('NREL2VAIL, forward', 'electric')]
assert fm['fuel_kg'] < fe['fuel_kg'] and fm['time_s'] < fe['time_s'], ('forward ranking', fm, fe)
# and it agrees with the drive of road.csv within 5 % (it shifts by speed alone, lower in the
# engine's speed range, and brakes with the engine only in proportion to the pedal)
assert abs(fm['fuel_kg'] / runs[('NREL2VAIL', 'mechanical')]['fuel_kg'] - 1) < 0.05, ('forward vs road.csv', fm)
print('PASS forward: mechanical %.2f kg in %.0f s < electric %.2f kg in %.0f s'
      % (fm['fuel_kg'], fm['time_s'], fe['fuel_kg'], fe['time_s']))
# seed 000 section 5: in steady state dT/dm of the coolant goes with m^-2 (the inverse square
# of the air flow); steady.yaml's sweep of the clutch engagement must be steady (the last two
# rows, 100 s apart, within 1 mK), keep the thermostat fully open, and give n = -2 +- 0.25
# (the model's Gc tables are bilinear, so the local slopes scatter by about 0.2)
a = d['airflow']
for p in a['points']:
    assert p['drift'] < 1e-3 and p['opening'] > 0.999, ('steady sweep', p)
ms = [p['m_air'] for p in a['points']]
assert all(x < y for x, y in zip(ms, ms[1:])), ('air flow grows with engagement', ms)
assert abs(a['exponent'] + 2) < 0.25, ('airflow exponent', a['exponent'])
print('PASS steady sweep: air flow %.2f..%.2f kg/s, |dT/dm| ~ m^%.2f (seed: m^-2)' % (ms[0], ms[-1], a['exponent']))
P
