#!/usr/bin/env bash
# example.sh -- the embedding example runs and its numbers follow the physics:
# the flow grows linearly with pump speed (q = w sqrt(R1/(R3 + c2))).
set -eu
EXE=${VTM_EXAMPLE_DIR:?}/embed
out=$("$EXE")
echo "$out"
python3 - "$out" <<'P'
import sys, math
rows = [l.split(",") for l in sys.argv[1].splitlines() if l[:1].isdigit()]
assert len(rows) == 3, rows
for w, m, T, work in rows:
    w, m = float(w), float(m)
    want = 1040 * w * math.sqrt(2.0 / (2.0e9 + 8.0e9))
    assert abs(m - want) < 1e-4 * want, (w, m, want)
assert float(rows[0][2]) > float(rows[2][2]) - 5  # jacket temperatures are sane
print("1 passed, 0 failed")
P
