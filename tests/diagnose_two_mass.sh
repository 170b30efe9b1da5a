#!/usr/bin/env bash
# diagnose_two_mass.sh -- issue 6 item 6 on the two-mass model (tests/diagnose/prove.py):
# an input lag, a sensor lag, a heat loss and a heat gain in the truth are each found by
# `vtm diagnose` first, with the parameter within 20 %, rmse after < 1.2 x noise and before
# > 5 x noise, and `vtm compare` on its --apply model shows that rmse; nothing is accepted
# on white noise alone, on AR(1)-correlated noise, nor on white noise over a slow drift.
set -u
VTM=${VTM_EXE:?VTM_EXE not set}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 "$(dirname "$0")/diagnose/prove.py" "$VTM" "$work" two_mass
