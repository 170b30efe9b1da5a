# expect: 2
# message: step must be positive
# at: 10:45
vtm: 1
name: fixed_step_zero
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: 10, solver: fixed, step: 0}
