# expect: 2
# message: refusing to overwrite
# command: compare
# args: cmp_exp.yaml --out cmp_data.csv
# setup: cp cmp_data.csv keep.csv
# after: cmp -s cmp_data.csv keep.csv
# after: test ! -s stdout.txt
# --out naming the experiment's data: refused, the data kept.
vtm: 1
name: cmp
inputs:
  load: {file: cmp_load.csv, time: {column: time, unit: s}, columns: {Q: {column: Q_W, unit: W}}}
components:
  block:   {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  heater:  {type: heat_source, node: block, Q: load.Q}
  skin:    {type: conductor, a: block, b: ambient, G: "40 W/K"}
simulation: {stop: "100 s"}
