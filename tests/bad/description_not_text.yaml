# expect: 2
# message: description must be text, not a list
# at: 7:14
# A list as description was silently dropped (exit 0).
vtm: 1
name: description_not_text
description: [a, b]
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
