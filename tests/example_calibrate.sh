#!/usr/bin/env bash
# example_calibrate.sh -- examples/calibrate.c on examples/calibrate/ (a bench test of a
# heated block, G = 40 W/K and C = 50 kJ/K with 0.1 K of seeded noise): the estimates
# are within 1 % and 4 standard errors of the truth, the rmse falls from > 1 K to about
# the noise, and the model run with the fitted values ends at the closed form
# T(4000 s) = Ta + Q/G (1 - exp(-G t / C)) of those values (to 1e-4 K).
set -eu
EXE=${VTM_EXAMPLE_DIR:?}/calibrate
SRC=${VTM_SOURCE_DIR:?}
out=$("$EXE" "$SRC/examples/calibrate/model.yaml" "$SRC/examples/calibrate/experiment.yaml" skin.G block.C)
echo "$out"
python3 - "$out" <<'P'
import sys, math
lines = sys.argv[1].splitlines()
est = {l.split(",")[0]: (float(l.split(",")[1]), float(l.split(",")[2])) for l in lines if l.count(",") == 3}
G, sG = est["skin.G"]
C, sC = est["block.C"]
assert abs(G - 40) < 0.4 and abs(G - 40) < 4 * sG, (G, sG)
assert abs(C - 5e4) < 500 and abs(C - 5e4) < 4 * sC, (C, sC)
rm = [l for l in lines if l.startswith("rmse before")][0].split()
before, after = float(rm[2].rstrip(",")), float(rm[4])
assert before > 1 and 0.07 < after < 0.12, (before, after)
T = [float(l.split()[4]) for l in lines if l.startswith("block.T at")][0]
want = 293.15 + 2000 / G * (1 - math.exp(-G * 4000 / C))
assert abs(T - want) < 1e-4, (T, want)
print("1 passed, 0 failed")
P
