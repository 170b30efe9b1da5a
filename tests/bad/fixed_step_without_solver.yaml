# expect: 2
# message: step is a setting of the fixed-step solver
# at: 10:30
vtm: 1
name: fixed_step_without_solver
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: 10, step: "1 ms"}
