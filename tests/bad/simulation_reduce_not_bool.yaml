# expect: 2
# message: reduce must be true or false, not 'sometimes'
# at: 11:32
# The switch of the structural reduction (docs/guide.md) takes true or false only.
vtm: 1
name: simulation_reduce_not_bool
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: 10, reduce: sometimes}
