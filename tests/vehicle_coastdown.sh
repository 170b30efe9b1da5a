#!/usr/bin/env bash
# vehicle_coastdown.sh -- calibrating a vehicle's road load on a coast-down: measured speeds
# from the closed form of m dv/dt = -(Crr m g + rho/2 CdA v^2) with Crr = 0.01 and
# CdA = 0.7 m^2 (1500 kg from 30 m/s, every 5 s for 150 s, before it stops), fitted by
# `vtm calibrate` from Crr = 0.007 and CdA = 0.5 m^2 with the vehicle's exact parameter
# sensitivities (--gradient sensitivity): both must come back within 1e-4 relative.
set -eu
VTM=${VTM_EXE:?VTM_EXE not set}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
python3 - <<'P'
import math
m, g, Crr, CdA, rho, v0 = 1500, 9.80665, 0.01, 0.7, 1.2, 30.0
a, b = Crr * g, 0.5 * rho * CdA / m
th0 = math.atan(v0 * math.sqrt(b / a))
with open("coast.csv", "w") as f:
    f.write("# closed-form coast-down, Crr 0.01, CdA 0.7 m^2, 1500 kg from 30 m/s\nt_s,v_mps\n")
    for k in range(31):
        t = 5.0 * k
        f.write("%g,%.12g\n" % (t, math.sqrt(a / b) * math.tan(th0 - math.sqrt(a * b) * t)))
P
cat > model.yaml <<'Y'
vtm: 1
name: coastdown
plugins: [vehicle]
components:
  car: {type: vehicle, mass: "1500 kg", Crr: 0.007, CdA: "0.5 m^2", v0: "30 m/s"}
simulation: {stop: "150 s", rtol: 1e-9, atol: 1e-9}
Y
cat > experiment.yaml <<'Y'
vtm-experiment: 1
name: coastdown
data: {file: coast.csv, time: {column: t_s, unit: s}}
measure:
  car.v: {column: v_mps, unit: m/s, sigma: "0.01 m/s"}
Y
"$VTM" calibrate model.yaml experiment.yaml --param car.Crr=0.001..0.05 \
    --param "car.CdA=0.1..2 m^2" --gradient sensitivity --format json --quiet > fit.json
python3 - <<'P'
import json
r = {p["name"]: p for p in json.load(open("fit.json"))["params"]}
crr, cda = r["car.Crr"], r["car.CdA"]
assert crr["gradient"] == "sensitivity" and cda["gradient"] == "sensitivity", (crr, cda)
assert abs(crr["value"] / 0.01 - 1) < 1e-4, crr
assert abs(cda["value"] / 0.7 - 1) < 1e-4, cda
print("PASS coast-down fit: Crr %.8f (0.01), CdA %.8f m^2 (0.7), from 0.007 and 0.5"
      % (crr["value"], cda["value"]))
P
