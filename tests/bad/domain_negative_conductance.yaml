# expect: 2
# message: G must be >= 0 W/K, not -40 W/K
# at: 9:48
vtm: 1
name: negative_conductance
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "-40 W/K"}
simulation: {stop: "3600 s"}
