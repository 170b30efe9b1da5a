#!/usr/bin/env bash
# worked_example.sh -- docs/worked_example.md cannot go stale: scripts/worked_example --check
# runs every command the page shows (on examples/worked/: a battery module bench log made by
# make_data from a truth with module.C = 52 kJ/K, skin.G = 6.5 W/K and a 180 s heater lag the
# model lacks, 0.04 K noise quantised to 0.1 K) in a temporary folder and fails when
#   - a number pasted on the page differs from what the command prints now (2 % or 2e-4),
#     or the before/after table differs, or a picture the page shows is missing;
#   - rmse before <= 10 x the noise (the truth model's rmse) for a measured variable, or the
#     plate's rmse after calibration alone <= 10 x the noise (the structured residual);
#   - vtm diagnose does not accept input_lag on heater.Q first and alone with tau within
#     20 % of 180 s, or accepts anything on the refitted model;
#   - the refit misses module.C, skin.G or the lag's tau by 2 % or more, or rmse after is
#     >= 1.2 x the noise for a measured variable.
# A check that fails prints FAIL with the two numbers. Python standard library only.
set -eu
VTM=${VTM_EXE:?VTM_EXE not set}
case $VTM in /*) ;; *) VTM=$PWD/$VTM ;; esac
SRC=${VTM_SOURCE_DIR:-$(cd "$(dirname "$0")/.." && pwd)}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
python3 "$SRC/scripts/worked_example" --check --vtm "$VTM" --out "$work"
