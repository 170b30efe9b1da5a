# expect: 2
# message: duplicate key 'T0' (first at 8:45)
# at: 8:60
# A parameter twice inside one component (a flow mapping): the last one used to win.
vtm: 1
name: dup_key_parameter
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC", T0: "932 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
