# expect: 2
# message: rtol must be above 0 and below 1, not 2
# at: 11:30
# A relative tolerance of 200 % accepts any answer; it ran with exit 0.
vtm: 1
name: simulation_rtol_not_fraction
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: 10, rtol: 2}
