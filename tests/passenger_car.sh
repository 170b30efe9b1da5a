#!/usr/bin/env bash
# passenger_car.sh -- the passenger car model (models/passenger_car/) predicts KIT Seat Leon
# trips it was not calibrated on: the documented command
#   vtm compare models/passenger_car/model.yaml models/passenger_car/experiment.yaml --data TRIP.csv
# must count every row of the trip (but a logging freeze's, which the experiment masks), and stay below the RMSE and bias bounds that
# docs/passenger_car.md states (a summer and a winter trip, both predicted: not used in the calibration). A model change that makes the
# prediction worse fails here.
set -eu
VTM=${VTM_EXE:?VTM_EXE not set}
root=$(cd "$(dirname "$0")/.." && pwd)
if ! "$VTM" help compare >/dev/null 2>&1; then
    echo "SKIP: this vtm has no compare command"
    exit 0
fi
cd "$root"
check() { # trip rows rmse_bound |mean|_bound [missing]
    local out
    out=$("$VTM" compare models/passenger_car/model.yaml models/passenger_car/experiment.yaml \
          --data "data/measured/kit_seat_leon/$1" --format json)
    python3 - "$out" "$@" <<'P'
import json, sys
out, trip, rows, rmse, bias = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
missing = int(sys.argv[6]) if len(sys.argv) > 6 else 0
v = json.loads(out)["experiments"][0]["variables"][0]
assert v["name"] == "jacket.T" and v["unit"] == "K", v
assert v["n"] == rows and v["n_missing"] == missing and v["n_masked"] == missing, (trip, v)
assert v["rmse"] < rmse, ("rmse", trip, v["rmse"], rmse)
assert abs(v["mean"]) < bias, ("mean", trip, v["mean"], bias)
assert v["max_abs"] >= v["rmse"] >= abs(v["mean"]), v
print("PASS %s: rmse %.3f K < %.2f, mean %+.3f K, max %.2f K" % (trip, v["rmse"], rmse, v["mean"], v["max_abs"]))
P
}
check kit_2017-08-07_Seat_Leon_KA_RT_Frei_1Hz.csv 3915 2.6 1.0
check kit_2018-02-23_Seat_Leon_S_S_Stau_1Hz.csv 1915 3.1 2.2
# the trip whose logger froze from 538 s to 1141 s: experiment.yaml's mask: {frozen: "60 s"}
# takes out the 603 stale rows (missing, not counted) and bridges the drive across them
check kit_2017-07-11_Seat_Leon_KA_KA_Stau_1Hz.csv 1614 1.85 0.85 603
