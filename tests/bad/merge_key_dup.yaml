# expect: 2
# message: duplicate key '<<' (first at 9:10)
# at: 9:18
# Two merge keys in one mapping: YAML writes one, with a list ([*a, *b]).
vtm: 1
name: merge_key_dup
components:
  block: &m {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  copy: {<<: *m, <<: *m}
