# expect: 3
# message: in component skin (conductor): G = -
# message: is outside its domain: it must be >= 0 W/K
vtm: 1
name: domain_reference_runtime
tables:
  # 40 W/K at t = 0 falling to 0 at 50 s, extrapolated linearly: negative after 50 s
  gfall: {x: {unit: s, values: [0, 50]}, y: {unit: W/K, values: [40, 0]}, extrapolation: linear}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: {lookup: gfall, x: time}}
simulation: {stop: "100 s"}
