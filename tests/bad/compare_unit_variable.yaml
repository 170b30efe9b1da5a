# expect: 2
# message: unit W does not fit the variable, which is in K
# where: exp.yaml:7:32
# command: compare
# args: exp.yaml
# setup: sed '7s/.*/  block.T: {column: T_C, unit: W}/' cmp_exp.yaml > exp.yaml
# A measured column whose unit does not fit the model variable.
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
