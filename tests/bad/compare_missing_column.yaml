# expect: 2
# message: no column 'T_D'
# message: did you mean 'T_C'
# where: exp.yaml:7:21
# command: compare
# args: exp.yaml
# setup: sed '7s/T_C/T_D/' cmp_exp.yaml > exp.yaml
# A measured column that the data lack.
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
