#!/usr/bin/env python3
"""make_data.py -- the lap and the engine maps of models/racecar_cooling (seed 001).

Seed 001 (Dallara/Claytex, race-car cooling for a driving simulator) gives the track
(Monza, sec. 5, Fig. 12), the inputs its model takes (vehicle speed, throttle, engine
speed; sec. 3, 4), the engine's heat rejection as a map of throttle and engine speed
(sec. 3.2, Fig. 8, no numbers), high engine speed (> 8500 rpm) at full throttle and low
speed (< 7000 rpm) at closed throttle (sec. 4), and the average ICE power of an
undetated lap, 66 % of the maximum (Fig. 13). It gives no lap data and no map values.
This script makes them from the assumptions below (every number here is ours unless a
seed section is named) and writes the CSV files beside it:

  lap.csv             10 laps of time [s], vehicle speed [km/h], throttle [1], engine speed [rpm]
  full_load.csv       full-load torque [N*m] vs engine speed [rpm]
  fuel_rate.csv       fuel mass flow [g/s] over engine speed [rpm] x load [1]
  heat_coolant.csv    heat to coolant [kW] over engine speed [rpm] x load [1]
  heat_oil.csv        heat to oil [kW] over engine speed [rpm] x load [1]

Run it from anywhere: python3 models/racecar_cooling/make_data.py (it prints the lap's
time, top speed, full-throttle share and mean power, which README.md quotes).
"""
import math, os

HERE = os.path.dirname(os.path.abspath(__file__))

# ---- engine (assumed: a naturally aspirated race engine, seed 001 sec. 6) ------------
RPM_MAX = 10000.0                       # rev limit
FULL_LOAD = [(4000, 330), (5000, 365), (6000, 395), (7000, 415), (8000, 428),
             (9000, 424), (10000, 375), (10500, 340)]   # N*m: 400 kW at 9000 rpm
P_MAX = 424 * 9000 * math.pi / 30       # [W] 399.6 kW
ETA_I = 0.38                            # indicated efficiency (fuel -> indicated work)
FRICTION_9000 = 0.15 * P_MAX            # friction power at 9000 rpm, ~ n^2
LHV = 43.0e6                            # [J/kg] gasoline, assumed (not the seed's diesel)
# Split of the fuel power (besides the indicated work): to coolant, to oil, rest exhaust;
# the friction power (part of the indicated work) ends as heat, FRIC_COOLANT of it in
# the coolant, the rest in the oil.
F_COOLANT, F_OIL, FRIC_COOLANT = 0.12, 0.03, 0.4


def interp(pts, x):
    if x <= pts[0][0]:
        return pts[0][1]
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if x <= x1:
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    return pts[-1][1]


def full_torque(rpm):
    return interp(FULL_LOAD, rpm)


def engine_point(rpm, load):
    """brake power, fuel power, heat to coolant, heat to oil [W] at rpm and load."""
    w = rpm * math.pi / 30
    Pb = load * full_torque(rpm) * w
    Pf_r = FRICTION_9000 * (rpm / 9000.0) ** 2
    Pfuel = (Pb + Pf_r) / ETA_I
    Qc = F_COOLANT * Pfuel + FRIC_COOLANT * Pf_r
    Qo = F_OIL * Pfuel + (1 - FRIC_COOLANT) * Pf_r
    return Pb, Pfuel, Qc, Qo


# ---- car and track (assumed; Monza, seed 001 Fig. 12) -------------------------------
MASS = 950.0            # [kg] with driver
CDA = 1.0               # [m^2] low-drag Monza trim
RHO = 1.15              # [kg/m^3] air at 35 degC
CRR = 0.015
ETA_DRIVE = 0.9         # gearbox and final drive
A_TRACTION = 0.7 * 9.81 # [m/s^2] longitudinal grip limit
A_BRAKE = 2.5 * 9.81    # [m/s^2] braking with downforce
LAP = 5793.0            # [m] Monza
# speed limits [km/h] over distance intervals [m] from the finish line
CORNERS = [(840, 920, 75),      # Variante del Rettifilo
           (1300, 1650, 290),   # Curva Biassono (Curva Grande), nearly flat
           (2110, 2190, 95),   # Variante della Roggia
           (2570, 2630, 175),   # Lesmo 1
           (2870, 2930, 165),   # Lesmo 2
           (3850, 4000, 175),   # Variante Ascari
           (5100, 5200, 205)]   # Parabolica
GEARS = [2.7, 2.05, 1.65, 1.38, 1.17, 1.0]
RPM_PER_MPS_TOP = 9800.0 / 87.5          # top gear: 9800 rpm at 315 km/h


def speed_limit(s):
    for a, b, v in CORNERS:
        if a <= s <= b:
            return v / 3.6
    return 1e9


def lap_profile(ds=1.0, p_max=P_MAX):
    n = int(LAP / ds)
    vmax = [speed_limit(i * ds) for i in range(n)]
    v = [0.0] * n
    v0 = 200 / 3.6
    for _ in range(3):  # periodic: the lap ends at the speed it starts
        # forward: full power (or grip), from v0
        v[0] = min(v0, vmax[0])
        for i in range(1, n):
            u = v[i - 1]
            drag = 0.5 * RHO * CDA * u * u + CRR * MASS * 9.81
            a = min(ETA_DRIVE * p_max / max(u, 5.0) / MASS, A_TRACTION) - drag / MASS
            v[i] = min(math.sqrt(max(u * u + 2 * a * ds, 0)), vmax[i])
        # backward: braking
        for i in range(n - 2, -1, -1):
            v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2 * A_BRAKE * ds))
        v0 = v[-1]
    return v, ds


def gear_rpm(v, accelerating):
    rpms = [v * RPM_PER_MPS_TOP * g for g in GEARS]
    if accelerating:  # upshift at 9800 rpm
        for r in rpms:
            if r <= 9800:
                return r
        return rpms[-1]
    for r in reversed(rpms):  # off throttle: the highest gear above 6000 rpm
        if r >= 6000:
            return min(r, 9800)
    return max(rpms[0], 4000)


def lap_time(p_max=P_MAX):
    """the lap's time [s] with the engine's full power p_max [W] (laps.py: a derated lap)"""
    v, ds = lap_profile(p_max=p_max)
    n = len(v)
    return sum(2 * ds / (v[i] + v[(i + 1) % n]) for i in range(n))


def lap_series():
    v, ds = lap_profile()
    n = len(v)
    t, rows = 0.0, []
    for i in range(n):
        u, un = v[i], v[(i + 1) % n]
        a = (un * un - u * u) / (2 * ds)
        drag = 0.5 * RHO * CDA * u * u + CRR * MASS * 9.81
        need = (MASS * a + drag) * u / ETA_DRIVE          # [W] at the engine
        rpm = gear_rpm(u, a > 0)
        avail = full_torque(rpm) * rpm * math.pi / 30
        thr = min(max(need / avail, 0.0), 1.0)
        rows.append((t, u, thr, rpm))
        t += 2 * ds / (u + un)
    return rows, t


def resample(rows, T, dt):
    out, j = [], 0
    k = 0
    while k * dt < T - 1e-9:
        tk = k * dt
        while j + 1 < len(rows) and rows[j + 1][0] <= tk:
            j += 1
        r0 = rows[j]
        r1 = rows[j + 1] if j + 1 < len(rows) else (T, *rows[0][1:])
        f = (tk - r0[0]) / (r1[0] - r0[0])
        out.append(tuple(a + f * (b - a) for a, b in zip(r0, r1)))
        k += 1
    return out


def main():
    rows, T = lap_series()
    lap = resample(rows, T, 0.5)
    n_laps = 10
    with open(os.path.join(HERE, 'lap.csv'), 'w') as f:
        f.write('# %d laps of a representative Monza lap, lap time %.4f s, made by make_data.py\n'
                '# from the assumptions written there (seed 001 gives the track, sec. 5, and the\n'
                '# inputs, sec. 4, not the data). Sampled every 0.5 s within a lap.\n'
                % (n_laps, T))
        f.write('time_s,speed_kmh,throttle,rpm\n')
        for k in range(n_laps):
            for (t, u, thr, rpm) in lap:
                f.write('%.3f,%.2f,%.4f,%.1f\n' % (k * T + t, u * 3.6, thr, rpm))
        f.write('%.3f,%.2f,%.4f,%.1f\n' % (n_laps * T, lap[0][1] * 3.6, lap[0][2], lap[0][3]))
    rpms = list(range(4000, 10501, 500))
    loads = [0, 0.25, 0.5, 0.75, 1.0]
    with open(os.path.join(HERE, 'full_load.csv'), 'w') as f:
        f.write('# full-load brake torque [N*m] vs engine speed [rpm], assumed (seed 001 Fig. 8\n'
                '# shows an ICE power map without numbers): 400 kW at 9000 rpm. make_data.py.\n')
        f.write('rpm,torque_Nm\n')
        for r, tq in FULL_LOAD:
            f.write('%d,%g\n' % (r, tq))
    heads = {
        'fuel_rate.csv': ('fuel mass flow [g/s]', lambda r, l: engine_point(r, l)[1] / LHV * 1e3),
        'heat_coolant.csv': ('heat to coolant [kW]', lambda r, l: engine_point(r, l)[2] * 1e-3),
        'heat_oil.csv': ('heat to oil [kW]', lambda r, l: engine_point(r, l)[3] * 1e-3),
    }
    for name, (what, fn) in heads.items():
        with open(os.path.join(HERE, name), 'w') as f:
            f.write('# %s over engine speed [rpm] (rows) x load [1] (columns: fraction of full\n'
                    '# load at that speed, the throttle of seed 001 sec. 3.2), made by make_data.py:\n'
                    '# fuel power = (brake + friction)/%.2f, friction %.0f kW at 9000 rpm ~ rpm^2;\n'
                    '# coolant %.2f of fuel + %.1f of friction; oil %.2f of fuel + %.1f of friction;\n'
                    '# LHV %.1f MJ/kg. Assumed: seed 001 Fig. 8 gives the map without numbers.\n'
                    % (what, ETA_I, FRICTION_9000 * 1e-3, F_COOLANT, FRIC_COOLANT, F_OIL,
                       1 - FRIC_COOLANT, LHV * 1e-6))
            f.write('rpm,' + ','.join('%g' % l for l in loads) + '\n')
            for r in rpms:
                f.write('%d,' % r + ','.join('%.4g' % fn(r, l) for l in loads) + '\n')
    # what README.md quotes
    P = [thr * full_torque(rpm) * rpm * math.pi / 30 for (_, _, thr, rpm) in lap]
    full = sum(1 for (_, _, thr, _) in lap if thr > 0.99) / len(lap)
    print('lap %.2f s, top speed %.1f km/h, full throttle %.0f %% of the time, mean power '
          '%.1f %% of %.1f kW, rpm %.0f..%.0f' %
          (T, max(r[1] for r in lap) * 3.6, 100 * full, 100 * sum(P) / len(P) / P_MAX,
           P_MAX * 1e-3, min(r[3] for r in lap), max(r[3] for r in lap)))


if __name__ == '__main__':
    main()
