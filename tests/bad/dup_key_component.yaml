# expect: 2
# message: duplicate key 'block' (first at 8:3)
# at: 10:3
# A component written twice in one mapping: the second used to replace the first silently.
vtm: 1
name: dup_key_component
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  block: {type: thermal_mass, C: "50 kJ/K", T0: "932 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
