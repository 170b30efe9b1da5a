# expect: 2
# message: the merge key '<<' takes a mapping or a list of mappings
# at: 8:15
# The YAML merge key is supported (YAML 1.1); merging a scalar is refused at the value.
vtm: 1
name: merge_key_bad
components:
  block: {<<: "50 kJ/K", type: thermal_mass, T0: "20 degC"}
