# expect: 2
# message: unknown method 'rk4' (euler or bdf2)
# at: 10:61
vtm: 1
name: fixed_unknown_method
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: 10, solver: fixed, step: "1 ms", method: rk4}
