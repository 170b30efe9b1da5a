# expect: 2
# message: a mapping key must be a scalar
# at: 8:5
# A complex key (? [a, b]) is not a name.
vtm: 1
name: mapping_key_not_scalar
components:
  ? [block, b]
  : {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
