# expect: 2
# message: mask frozen must be a positive time
# where: exp.yaml:11:16
# command: compare
# args: exp.yaml
# setup: cp cmp_exp.yaml exp.yaml && printf '%s\n' 'mask: {frozen: "0 s"}' >> exp.yaml
# mask frozen of zero would mask every repeated row: refused.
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
