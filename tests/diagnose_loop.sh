#!/usr/bin/env bash
# diagnose_loop.sh -- issue 6 item 6 on the coolant loop (tests/diagnose/prove.py): a fouled
# radiator (gc_scale), a shifted thermostat and recirculated inlet air (inlet_offset) in the
# truth are each found by `vtm diagnose` first, with the parameter within 20 %, rmse after
# < 1.2 x noise and before > 5 x noise, and `vtm compare` on its --apply model shows that
# rmse; nothing is accepted on noise alone; SIGINT stops a diagnosis (exit 3).
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 "$(dirname "$0")/diagnose/prove.py" "$VTM" "$work" loop
rc=$?
# SIGINT stops a diagnosis between runs: exit 3 and a message (a 1-hour, 1 Hz experiment of
# the loop takes seconds; the signal comes 0.3 s after the start, and again until it ends)
python3 - "$VTM" "$work" "$(cd "$(dirname "$0")" && pwd)/diagnose" <<'P' || rc=1
import os, signal, subprocess, sys, time
sys.path.insert(0, sys.argv[3])
import prove
vtm, work = sys.argv[1], sys.argv[2]
nominal, exp = prove.make_case(vtm, work, "interrupt", dict(prove.CASES["gc_scale"], dt=1, seed=41))
p = subprocess.Popen([vtm, "diagnose", nominal, exp], cwd=work, stdout=subprocess.DEVNULL,
                     stderr=subprocess.PIPE, text=True)
time.sleep(0.3)
while p.poll() is None:
    p.send_signal(signal.SIGINT)
    time.sleep(0.2)
err = p.stderr.read()
ok = p.returncode == 3 and "interrupted" in err
print(("PASS" if ok else "FAIL") + f" diagnose under SIGINT: exit {p.returncode} ({err.strip()[:120]})")
sys.exit(0 if ok else 1)
P
exit $rc
