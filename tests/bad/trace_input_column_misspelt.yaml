# expect: 2
# message: trace variable g.GG: input g has no column 'GG' (did you mean 'G'?)
# at: 12:56
# command: check
vtm: 1
name: trace_input_column_misspelt
inputs:
  g: {file: g_ramp.csv, time: {column: t, unit: s}, columns: {G: {column: G, unit: W/K}}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
outputs:
  traces: {file: out.csv, interval: "1 s", variables: [g.GG]}
simulation: {stop: "10 s"}
