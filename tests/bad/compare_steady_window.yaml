# expect: 2
# message: a steady experiment has no window
# where: exp.yaml:6:1
# command: compare
# args: exp.yaml
# setup: printf 'Q_W,T_C\n1000,45\n2000,70\n' > p.csv
# setup: printf 'vtm-experiment: 1\nsteady: true\ndata: {file: p.csv}\nmeasure:\n  block.T: {column: T_C, unit: degC}\nwindow: {start: 0}\n' > exp.yaml
# steady: true with a window: its rows are operating points, not times.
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
