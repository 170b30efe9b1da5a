# expect: 2
# message: a second YAML document
# at: 11:1
# A '---' starting a second document: it used to be ignored.
vtm: 1
name: second_document
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
---
vtm: 1
name: other
