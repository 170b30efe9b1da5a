# expect: 2
# message: trace variable gg.G: no component 'gg' (did you mean 'g'?)
# command: check
vtm: 1
name: trace_input_misspelt
inputs:
  g: {file: g_ramp.csv, time: {column: t, unit: s}, columns: {G: {column: G, unit: W/K}}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
outputs:
  traces: {file: out.csv, interval: "1 s", variables: [gg.G]}
simulation: {stop: "10 s"}
