# expect: 2
# message: stop (10 s) must come after start (10 s)
# at: 11:31
# Refused, but at the simulation mapping instead of the value.
vtm: 1
name: simulation_stop_not_after_start
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {start: 10, stop: 10}
