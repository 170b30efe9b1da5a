# expect: 3
# message: in component skin (conductor): G = -
# message: is outside its domain: it must be >= 0 W/K
vtm: 1
name: domain_reference_runtime
inputs:
  g: {file: g_ramp.csv, time: {column: t, unit: s}, columns: {G: {column: G, unit: W/K}}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: g.G}
simulation: {stop: "100 s"}
