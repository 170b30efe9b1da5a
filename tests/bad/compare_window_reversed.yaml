# expect: 2
# message: start 50 s must come before stop 20 s
# where: exp.yaml:10:9
# command: compare
# args: exp.yaml
# setup: sed '10s/.*/window: {start: "50 s", stop: "20 s"}/' cmp_exp.yaml > exp.yaml
# A window whose start is not before its stop.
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
