# expect: 2
# message: no component 'blok'
# at: 9:40
vtm: 1
name: dangling
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: blok, G: "40 W/K"}
