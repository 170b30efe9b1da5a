#!/usr/bin/env bash
# model_ev_thermal.sh -- models/ev_thermal (seed 003) keeps the numbers README.md's
# ev_thermal section documents (made by scripts/ev_thermal_study, whose functions this
# reuses): NEDC, US06 and dimensioning range with and without the thermal loads, the thermal
# loads' share, top speed, a closed energy balance, the dimensioning cycle's compressor energy
# and configurations (1 and 2, no thermal derating), the motors' against the battery's heat at
# low and high power (seed Fig. 26; +-10 %), and the fast-charge cooling table at 100
# and 150 kW. Tolerances: +-3 km on NEDC (530 km), +-4 km on US06 (375 km) and dimensioning
# (165 km), 0.1 kWh on the compressor energy, 0.05 kW on the 100 kW heats, 0.1 kW at 150 kW;
# the compressor power is the chiller's heat over the COP 1.3 exactly.
set -eu
: "${VTM_EXE:?VTM_EXE not set}"
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
python3 - "$root" <<'P'
import sys, tempfile
from importlib.machinery import SourceFileLoader
st = SourceFileLoader("ev_thermal_study", sys.argv[1] + "/scripts/ev_thermal_study").load_module()
work = tempfile.mkdtemp(prefix="model_ev_thermal_")
e_avail = st.available_kwh()
assert abs(e_avail - 96.62) < 0.01, e_avail  # 108 x 296 A*h x integral of OCV, 0.15..0.95

def near(what, got, want, tol):
    assert abs(got - want) <= tol, "%s: %g, want %g +- %g" % (what, got, want, tol)
    print("PASS %s: %.4g (%g +- %g)" % (what, got, want, tol))

rows, e = st.run("model.yaml", work, "nedc")
nedc = st.extrapolated(rows, e_avail)
near("NEDC range with thermal loads [km]", nedc["with"], 530, 3)
near("NEDC range without thermal loads [km]", nedc["without"], 532, 3)
near("NEDC thermal loads' share [%]", 100 * (1 - nedc["with"] / nedc["without"]), 0.4, 0.25)
near("NEDC top speed [km/h]", nedc["top"], 120, 1)
near("NEDC largest speed shortfall [km/h]", nedc["lag"], 1.7, 1.0)
terms = [abs(v) for k, v in e.items() if k[1] != "residual"]
near("NEDC energy residual / largest term", abs(e[("balance", "residual")]) / max(terms), 0, 1e-4)
# the pack's terminal work = what the motors, pumps and compressor took as work_in (the
# fans, an electrical load no component books, stay off in the NEDC: coolant below 45 degC)
assert max(r["thermal_loads.y"] for r in rows) < 0.3, "fans on in the NEDC"
near("battery work_out - motors - pumps - chiller [kWh]",
     (e[("battery", "work_out")] - sum(e[(m, "work_in")] for m in ("front", "rear_1", "rear_2", "pump_b", "pump_p", "chiller"))) / 3.6e6,
     0, 1e-4)

us06 = st.extrapolated(st.run("us06.yaml", work, "us06")[0], e_avail)
near("US06 range with thermal loads [km]", us06["with"], 375, 4)
near("US06 / NEDC range", us06["with"] / nedc["with"], 0.708, 0.01)

dim = st.dimensioning(work, "dim")
near("dimensioning range with thermal loads [km]", dim["with"], 165, 4)
near("dimensioning range without thermal loads [km]", dim["without"], 167, 4)
near("dimensioning compressor energy [kWh]", dim["compressor"], 0.54, 0.1)
near("dimensioning top speed [km/h]", dim["top"], 220, 1)
assert dim["configs"] == [1, 2] and dim["derate_first"] is None, dim
# seed Fig. 26: the motors' heat above the battery's at low power, below it at high power
lo, hi = dim["split"]["low"], dim["split"]["high"]
near("dimensioning, traction < 150 kW: motors' heat [kW]", lo[1], 13.4, 1)
near("dimensioning, traction < 150 kW: battery heat [kW]", lo[2], 3.3, 0.5)
near("dimensioning, traction > 250 kW: motors' heat [kW]", hi[1], 29.8, 3)
near("dimensioning, traction > 250 kW: battery heat [kW]", hi[2], 78.3, 8)

for P, heat, chill in ((100, 3.81, 0.09), (150, 8.00, 4.28)):
    r = st.run("fast_charge.yaml", work, "fc%d" % P, ["battery.power=-%d kW" % P])[0][-1]
    tol = 0.05 if P == 100 else 0.1
    near("fast charge %d kW: battery heat [kW]" % P, r["battery.Q_loss"], heat, tol)
    near("fast charge %d kW: radiator [kW]" % P, r["rad_A.Q"], 3.82, 0.05)
    near("fast charge %d kW: chiller [kW]" % P, r["chiller.Q"], chill, tol)
    near("fast charge %d kW: compressor x COP - chiller [kW]" % P, r["chiller.W"] * 1.3 - r["chiller.Q"], 0, 1e-6)
    near("fast charge %d kW: battery coolant out [degC]" % P, r["plate.T"], 45, 0.01)
    near("fast charge %d kW: coolant flow [L/min]" % P, r["pump_b.V_flow"], 15.3, 0.3)
P
