#!/usr/bin/env bash
# model_vehicle_nrel2vail.sh -- models/vehicle_nrel2vail (the UDDS car of the vehicle plugin
# on the measured NREL2VAIL mountain road, grade from its road table) runs from the repo root
# and keeps what its README section states: the car's distance within 50 m of the recorded
# 139.745 km, its elevation (integrated from the grade of the table at its own position)
# within 5 m of the recorded elevation all the way, the stored energy m g dz of the 803 m
# climb (0.5 %), the driver within 2 km/h, the balance closed, vtm check --jacobian clean.
set -eu
VTM=${VTM_EXE:?VTM_EXE not set}
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$root"
"$VTM" run models/vehicle_nrel2vail/model.yaml --out "$work/t.csv" --energy "$work/e.csv" --quiet
"$VTM" check --jacobian models/vehicle_nrel2vail/model.yaml > "$work/check.txt"
python3 - "$work/t.csv" "$work/e.csv" <<'P'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
col = lambda n: [float(r[n]) for r in rows]
err = max(abs(a - b) for a, b in zip(col("cycle.speed [km/h]"), col("car.v [km/h]")))
dx = col("car.x [m]")[-1] - col("cycle.distance [m]")[-1]
dz = max(abs(a - b) for a, b in zip(col("car.elevation [m]"), col("cycle.elevation [m]")))
E = {(r["component"], r["kind"]): float(r["energy [J]"]) for r in csv.DictReader(open(sys.argv[2]))}
climb = 1500 * 9.80665 * (col("car.elevation [m]")[-1] - col("car.elevation [m]")[0])
big = max(abs(v) for (c, k), v in E.items() if k not in ("stored", "transfer", "residual"))
res = E[("balance", "residual")]
assert err < 2.0, ("tracking", err)
assert abs(dx) < 50, ("distance", dx)
assert dz < 5, ("elevation", dz)
assert abs(E[("car", "stored")] - climb) < 5e-3 * climb, ("stored", E[("car", "stored")], climb)
assert abs(res) < 1e-5 * big, ("balance", res, big)
print("PASS vehicle_nrel2vail: worst %.2f km/h, distance %+.1f m, elevation within %.2f m, "
      "climb %.2f kWh, wheel work %.2f kWh, balance %.2g J of %.3g J"
      % (err, dx, dz, climb / 3.6e6, E[("car", "work_in")] / 3.6e6, res, big))
P
