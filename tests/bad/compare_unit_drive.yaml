# expect: 2
# message: does not fit input load column Q, which is in W
# where: exp.yaml:5:38
# command: compare
# args: exp.yaml
# setup: sed '5s/unit: W/unit: degC/' cmp_exp.yaml > exp.yaml
# A drive column whose unit does not fit the model input's column.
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
