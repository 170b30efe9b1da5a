# expect: 2
# message: skin (conductor): G must be >= 0 W/K, not -40 W/K: input g column G has it at t = 100 s
# at: 11:48
vtm: 1
name: domain_input_column
inputs:
  g: {file: g_ramp.csv, time: {column: t, unit: s}, columns: {G: {column: G, unit: W/K}}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: g.G}
simulation: {stop: "100 s"}
