# expect: 2
# message: output file exp.svg (--plot): it is exp.svg, an input of the run; refusing to overwrite it
# command: compare
# args: exp.svg --plot exp.svg
# setup: cp cmp_exp.yaml exp.svg
# after: cmp -s cmp_exp.yaml exp.svg
# after: test ! -s stdout.txt
# --plot naming the experiment file (whatever its name): refused before any run, the file kept.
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
