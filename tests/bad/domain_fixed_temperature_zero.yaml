# expect: 2
# message: T must be > 0 K, not -273.15 degC = 0 K
# at: 8:37
vtm: 1
name: fixed_temperature_zero
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "-273.15 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
