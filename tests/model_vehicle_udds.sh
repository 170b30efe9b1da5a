#!/usr/bin/env bash
# model_vehicle_udds.sh -- models/vehicle_udds (the PI driver, 5-speed gearbox and final drive
# of the vehicle plugin on UDDS) runs from the repo root with the command its README section
# shows, and keeps the numbers that section states: the UDDS distance (11.99 km, EPA 7.45 mi),
# the driver within 2 km/h of the cycle at every second, the wheel work 1.389 kWh (1 %), the
# gear oil heat, all five gears used, the energy balance closed, and vtm check --jacobian clean.
set -eu
VTM=${VTM_EXE:?VTM_EXE not set}
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$root"
"$VTM" run models/vehicle_udds/model.yaml --out "$work/t.csv" --energy "$work/e.csv" --quiet
"$VTM" check --jacobian models/vehicle_udds/model.yaml > "$work/check.txt"
python3 - "$work/t.csv" "$work/e.csv" <<'P'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
col = lambda n: [float(r[n]) for r in rows]
err = max(abs(a - b) for a, b in zip(col("cycle.speed [km/h]"), col("car.v [km/h]")))
x = col("car.x [m]")[-1]
gears = set(col("shift.gear [1]"))
E = {(r["component"], r["kind"]): float(r["energy [J]"]) for r in csv.DictReader(open(sys.argv[2]))}
wheel = E[("car", "work_in")] / 3.6e6
big = max(abs(v) for (c, k), v in E.items() if k not in ("stored", "transfer", "residual"))
res = E[("balance", "residual")]
oil = E[("gearbox", "work_in")] + E[("final", "work_in")]
assert err < 2.0, ("tracking", err)
assert abs(x - 11990) < 15, ("distance", x)
assert gears == {1, 2, 3, 4, 5}, gears
assert abs(wheel - 1.389) < 0.014, ("wheel work kWh", wheel)
assert abs(res) < 1e-5 * big, ("balance", res, big)
assert abs(oil - E[("oil", "stored")] - E[("air", "heat_out")]) < 1e-4 * oil, ("oil", oil)
print("PASS vehicle_udds: worst %.2f km/h, %.0f m, wheel work %.3f kWh, gear oil %.1f kJ, "
      "balance %.2g J of %.3g J" % (err, x, wheel, oil / 1e3, res, big))
P
