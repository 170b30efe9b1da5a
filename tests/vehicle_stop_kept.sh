#!/usr/bin/env bash
# vehicle_stop_kept.sh -- models/vehicle_nrel2vail's first 100 s (held on the hill by the PI
# driver, v -> 0 from below at rest for 43 s, then off) at rtol = atol = 1e-6, 5e-7 and 3e-7,
# with and without the kink window (VTM_KINK_WINDOW=0), to stop = 100 and 120 s, against the
# same at 1e-10: car.v within 300 rtol of its largest value at every output, and the friction
# mode (car.moving) the sign of v wherever the car moves (|v| > 1 mm/s). A moving mode kept
# by its forces at its stop root used to leave v on the wrong side (BWD at v ~ +1e-10 m/s,
# the corrector's noise), so the next stop was never crossed: the car drove off at 54 s still
# BWD, its friction 264 N forward, until a restart at 60.6 s (0.49 km/h off at 70.9 s at
# 1e-6 with the window, 0.49 at 5e-7 without it; plugins/vehicle/vehicle.c event).
set -eu
VTM=${VTM_EXE:?VTM_EXE not set}
root=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
sed -e "s#\.\./\.\./data#$root/data#g" \
    -e 's#variables: \[{var: cycle.speed.*#variables: [{var: car.v, unit: km/h}, car.moving]#' \
    -e '/^ *cycle.distance, car.elevation/d' -e '/^ *{var: car.P_traction/d' \
    "$root/models/vehicle_nrel2vail/model.yaml" > "$work/m.yaml"
grep -q 'variables: \[{var: car.v, unit: km/h}, car.moving\]' "$work/m.yaml"
fails=0
for stop in 100 120; do
    "$VTM" run "$work/m.yaml" --quiet --set simulation.stop=$stop --set simulation.rtol=1e-10 \
        --set simulation.atol=1e-10 --out "$work/ref$stop.csv" --energy "$work/e.csv"
    for tol in 1e-6 5e-7 3e-7; do
        for kw in 1 0; do
            VTM_KINK_WINDOW=$kw "$VTM" run "$work/m.yaml" --quiet --set simulation.stop=$stop \
                --set simulation.rtol=$tol --set simulation.atol=$tol \
                --out "$work/t$stop-$tol-$kw.csv" --energy "$work/e.csv"
            python3 - "$work/t$stop-$tol-$kw.csv" "$work/ref$stop.csv" $tol \
                "stop $stop rtol $tol window $kw" <<'P' || fails=$((fails + 1))
import csv, sys
rd = lambda f: [[float(x) for x in r] for r in list(csv.reader(open(f)))[1:]]
t, r, tol, what = rd(sys.argv[1]), rd(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
assert len(t) == len(r) and len(t) >= 10, (what, len(t), len(r))
vmax = max(abs(x[1]) for x in r)
err, at = max((abs(a[1] - b[1]), a[0]) for a, b in zip(t, r))
assert err <= 300 * tol * vmax, (what, "car.v off by %.3g km/h at %g s, bound %.3g" % (err, at, 300 * tol * vmax))
for x in t:
    assert abs(x[1]) < 3.6e-3 or x[2] == (1 if x[1] > 0 else -1), (what, "moving", x)
print("PASS %s: car.v within %.2g km/h (%.2g rtol of %.1f km/h)" % (what, err, err / (tol * vmax), vmax))
P
        done
    done
done
echo "$fails of 12 runs failed"
[ "$fails" = 0 ]
