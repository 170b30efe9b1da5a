# expect: 2
# message: a NUL character (\0) in a scalar
# at: 8:17
# A "\0" escape would end the text there: the type read as thermal_mass.
vtm: 1
name: yaml_nul_escape
components:
  block: {type: "thermal_mass\0junk", C: "50 kJ/K", T0: "20 degC"}
