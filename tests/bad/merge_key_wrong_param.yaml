# expect: 2
# message: has no parameter 'a'
# at: 9:33
# A merged key keeps its own place: the error points at the anchored text it came from.
vtm: 1
name: merge_key_wrong_param
components:
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: &base {type: conductor, a: block, b: amb, G: "40 W/K"}
  block: {<<: *base, type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
