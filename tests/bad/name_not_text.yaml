# expect: 2
# message: name must be text
# at: 6:7
# 'name: ~' (null) and 'name:' (empty) were accepted with exit 0.
vtm: 1
name: ~
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
