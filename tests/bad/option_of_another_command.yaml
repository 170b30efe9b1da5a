# expect: 1
# message: vtm: --out is not an option of vtm check
# message: usage: vtm check FILE
# command: check
# args: --out check.csv
# after: test ! -e check.csv
# `vtm check` took `--out` (a run option) and ignored it; each command takes the
# options its usage lists.
vtm: 1
name: option_of_another_command
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
