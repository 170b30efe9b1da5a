# expect: 2
# message: no column 'T_C' in other.csv
# where: cmp_exp.yaml:7:21
# command: compare
# args: cmp_exp.yaml --data other.csv
# setup: sed 's/T_C/T_x/' cmp_data.csv > other.csv
# --data with a file that lacks a column: the error names it and points at the experiment.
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
