# expect: 3
# message: operating point 1 (p.csv line 2) is not steady after 1e+06 s
# message: block.T
# command: compare
# args: exp.yaml
# setup: printf 'Q_W,T_C\n1000,45\n2000,70\n' > p.csv
# setup: printf 'vtm-experiment: 1\nsteady: true\nsettle: "1e6 s"\ndata: {file: p.csv}\ndrive:\n  load: {Q: {column: Q_W, unit: W}}\nmeasure:\n  block.T: {column: T_C, unit: degC}\n' > exp.yaml
# A model with no steady state (heated, no loss): exit 3 naming the point and the unknown.
vtm: 1
name: compare_steady_drift
inputs:
  load: {file: cmp_load.csv, time: {column: time, unit: s}, columns: {Q: {column: Q_W, unit: W}}}
components:
  block:   {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  heater:  {type: heat_source, node: block, Q: load.Q}
simulation: {stop: "100 s"}
