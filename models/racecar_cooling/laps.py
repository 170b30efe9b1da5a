#!/usr/bin/env python3
"""laps.py -- the per-lap numbers of models/racecar_cooling (seed 001), and its study.

  python3 models/racecar_cooling/laps.py [--vtm PATH] [--set NAME=VALUE]... [FILE]
      FILE a model (run with vtm; default models/racecar_cooling/model.yaml) or the
      traces CSV of one; prints one row per lap: the maximum coolant (engine outlet) and
      oil (engine outlet) temperature, the largest power derating (1 - min derate), the
      mean brake power as a share of the full power (399.6 kW), the mean power lost to
      derating and the energy it takes, a lap-time estimate (below) and the fuel burnt.
  python3 models/racecar_cooling/laps.py --study [--vtm PATH]
      runs the outings and the radiator variants and prints the Markdown tables of
      README.md (section racecar_cooling) beside the seed's Fig. 13, and the heat
      rejection lag's effect on the coolant temperature beside the seed's validation
      residual (sec. 4). Every command it runs is printed under the tables.

The lap-time estimate: the lap of make_data.py (a point-mass car at full power where it
accelerates) run again with the engine's full power multiplied by the lap's mean
`derate` while the throttle is fully open. The lap input itself does not change with
derating (the seed's model had the vehicle and the driver in the loop; ours takes the
lap as a time series), so this is an estimate of what the lost power costs, not a
simulation of the slower lap.
"""
import argparse, csv, math, os, re, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.dont_write_bytecode = True  # no __pycache__ in the model folder
sys.path.insert(0, HERE)
import make_data  # noqa: E402  (the lap and its car)

P_FULL = make_data.P_MAX  # [W]
N_LAPS = 10


def lap_time_of_file():
    with open(os.path.join(HERE, 'lap.csv')) as f:
        m = re.search(r'lap time ([0-9.]+) s', f.readline())
    return float(m.group(1))


def run(vtm, model, sets, work):
    base = os.path.splitext(os.path.basename(model))[0]
    out, energy = os.path.join(work, base + '.csv'), os.path.join(work, base + '_energy.csv')
    cmd = [vtm, 'run', model, '--out', out, '--energy', energy]
    for s in sets:
        cmd += ['--set', s]
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    if r.returncode:
        sys.exit('%s\n%s' % (' '.join(cmd), r.stderr))
    shown = [os.path.relpath(vtm, ROOT) if vtm.startswith(ROOT) else vtm, 'run', model]
    shown += sum((['--set', s] for s in sets), [])
    return out, energy, ' '.join(shown), r.stderr


def read_traces(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    col = {h.split(' [')[0]: i for i, h in enumerate(rows[0])}
    return col, [[float(x) for x in r] for r in rows[1:] if r]


def energy_closure(path):
    """(residual, largest heat or work term) [J] of an energy CSV"""
    res, big = None, 0.0
    with open(path) as f:
        for r in csv.reader(f):
            if not r or r[0].startswith('#') or r[0] == 'component':
                continue
            if r[0] == 'balance':
                res = float(r[2])
            elif r[1] in ('heat_in', 'heat_out', 'work_in', 'work_out', 'fuel', 'stored'):
                big = max(big, abs(float(r[2])))
    return res, big


def at(col, data, name, t):
    """variable `name` at time t, linear between the trace's rows"""
    c = col[name]
    for a, b in zip(data, data[1:]):
        if a[0] <= t <= b[0]:
            return a[c] + (b[c] - a[c]) * (t - a[0]) / (b[0] - a[0])
    return data[-1][c]


def per_lap(col, data, T):
    laps = []
    base_time = make_data.lap_time()
    for k in range(N_LAPS):
        L = [r for r in data if k * T - 1e-6 <= r[0] <= (k + 1) * T + 1e-6]
        dt = [(L[i + 1][0] - L[i][0]) for i in range(len(L) - 1)]
        span = sum(dt)

        def mean(name):
            c = col[name]
            return sum(0.5 * (L[i][c] + L[i + 1][c]) * dt[i] for i in range(len(dt))) / span

        full = [r[col['eng.derate']] for r in L if r[col['lap.throttle']] > 0.999]
        d_full = sum(full) / len(full)
        laps.append({
            'lap': k + 1,
            'Tc': max(r[col['jacket.T']] for r in L),
            'To': max(r[col['gallery.T']] for r in L),
            'derate': 100 * (1 - min(r[col['eng.derate']] for r in L)),
            'power': 100 * mean('eng.power') * 1e3 / P_FULL,
            'lost': mean('eng.power_lost'),
            'lost_MJ': mean('eng.power_lost') * 1e3 * span * 1e-6,
            'dt_lap': make_data.lap_time(P_FULL * d_full) - base_time,
            'fuel': at(col, data, 'eng.fuel_used', (k + 1) * T) - at(col, data, 'eng.fuel_used', k * T),
        })
    return laps


def laps_of(vtm, model, sets, work):
    out, energy, cmd, err = run(vtm, model, sets, work)
    col, data = read_traces(out)
    return per_lap(col, data, lap_time_of_file()), energy_closure(energy), cmd, (col, data)


def print_laps(laps):
    print('| lap | max coolant [degC] | max oil [degC] | max derating [%] | mean power [%] '
          '| mean power lost [kW] | energy lost [MJ] | lap time estimate [s] | fuel [kg] |')
    print('|---|---|---|---|---|---|---|---|---|')
    for l in laps:
        print('| %d | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f | REF%+.1f | %.3f |' %
              (l['lap'], l['Tc'], l['To'], l['derate'], l['power'], l['lost'], l['lost_MJ'],
               l['dt_lap'], l['fuel']))


# seed 001 Fig. 13: max power derating [%] and mean ICE power [%] in laps 1, 2, 3, 10;
# lap time (REF + s) in laps 1, 2, 3, 10
SEED = {
    'outing1': ((0, 0, 0, 0), (66, 65, 65, 66), (0, 0.3, 0.2, 0)),
    'outing2': ((0, 8, 13, 17), (66, 64, 61, 58), (0, 0.6, 1.4, 2.3)),
    'model': ((0, 9, 13, 17), (66, 63, 61, 58), (0, 0.8, 1.4, 2.3)),
}
CASES = [
    ('model', 'models/racecar_cooling/model.yaml', 'outing 3: 35 degC, from 89 degC'),
    ('outing1', 'models/racecar_cooling/outing1.yaml', 'outing 1: 25 degC, from 89 degC'),
    ('outing2', 'models/racecar_cooling/outing2.yaml', 'outing 2: 35 degC, from 80 degC'),
    ('radiator_minus15', 'models/racecar_cooling/radiator_minus15.yaml', 'outing 3, radiators -15 %'),
    ('radiator_plus15', 'models/racecar_cooling/radiator_plus15.yaml', 'outing 3, radiators +15 %'),
    ('lag', 'models/racecar_cooling/lag.yaml', 'outing 3, heat rejection lag tau 5 s'),
]


def study(vtm, work):
    cmds = []
    print('| case | max derating [%] laps 1/2/3/10 (seed) | mean power [%] laps 1/2/3/10 (seed) '
          '| max coolant / oil lap 10 [degC] | lap time estimate lap 10 (seed) | energy residual |')
    print('|---|---|---|---|---|---|')
    traces = {}
    for key, model, what in CASES:
        laps, (res, big), cmd, tr = laps_of(vtm, model, [], work)
        traces[key] = tr
        cmds.append(cmd)
        pick = [laps[i] for i in (0, 1, 2, 9)]
        seed = SEED.get(key)
        der = '/'.join('%.1f' % l['derate'] for l in pick)
        pw = '/'.join('%.0f' % l['power'] for l in pick)
        if seed:
            der += ' (%s)' % '/'.join('%d' % v for v in seed[0])
            pw += ' (%s)' % '/'.join('%d' % v for v in seed[1])
        lt = 'REF%+.1f s' % pick[3]['dt_lap'] + (' (REF%+.1f s)' % seed[2][3] if seed else '')
        print('| %s | %s | %s | %.1f / %.1f | %s | %.1e of %.3g J |' %
              (what, der, pw, pick[3]['Tc'], pick[3]['To'], lt, res, big))
    print()
    # the lag: how far the coolant temperature without it is from the one with it
    print('Heat rejection lag (seed 001 sec. 4): coolant temperature without the lag minus with '
          'it, over the 10 laps, beside the seed\'s simulated minus measured:')
    print()
    print('| tau [s] | max [K] | min [K] | mean [K] | RMSE [K] |')
    print('|---|---|---|---|---|')
    col0, d0 = traces['model']
    for tau in (2, 5, 10):
        laps, _, cmd, (col, d) = laps_of(vtm, 'models/racecar_cooling/lag.yaml',
                                         ['eng.tau=%g' % tau], work)
        cmds.append(cmd)
        diff = [a[col0['jacket.T']] - b[col['jacket.T']] for a, b in zip(d0, d)]
        print('| %g | %+.2f | %+.2f | %+.2f | %.2f |' %
              (tau, max(diff), min(diff), sum(diff) / len(diff),
               math.sqrt(sum(x * x for x in diff) / len(diff))))
    print('| seed 001, simulated - measured on the track | +2.7 | about -2.7 | +0.2 | 1.0 |')
    print()
    print('Commands (from the repository root):')
    print()
    for c in cmds:
        print('    ' + c)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('file', nargs='?', default='models/racecar_cooling/model.yaml')
    ap.add_argument('--vtm', default=os.path.join(ROOT, 'build/cli/vtm'))
    ap.add_argument('--set', action='append', default=[])
    ap.add_argument('--study', action='store_true')
    o = ap.parse_args()
    vtm = os.path.abspath(o.vtm)
    with tempfile.TemporaryDirectory() as work:
        if o.study:
            study(vtm, work)
            return
        if o.file.endswith('.csv'):
            col, data = read_traces(o.file)
            print_laps(per_lap(col, data, lap_time_of_file()))
            return
        laps, (res, big), cmd, _ = laps_of(vtm, o.file, o.set, work)
        print_laps(laps)
        print()
        print('energy residual %.3g J of largest term %.4g J; %s' % (res, big, cmd))


if __name__ == '__main__':
    main()
