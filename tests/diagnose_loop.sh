#!/usr/bin/env bash
# diagnose_loop.sh -- issue 6 item 6 on the coolant loop (tests/diagnose/prove.py): a fouled
# radiator (gc_scale), a shifted thermostat and recirculated inlet air (inlet_offset) in the
# truth are each found by `vtm diagnose` first, with the parameter within 20 %, rmse after
# < 1.2 x noise and before > 5 x noise, and `vtm compare` on its --apply model shows that
# rmse; nothing is accepted on noise alone.
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 "$(dirname "$0")/diagnose/prove.py" "$VTM" "$work" loop
