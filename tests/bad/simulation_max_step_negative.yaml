# expect: 2
# message: max_step must be positive (or 0: no limit), not -1 s
# at: 11:34
# A negative max_step was accepted and ignored (exit 0).
vtm: 1
name: simulation_max_step_negative
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: 10, max_step: -1}
