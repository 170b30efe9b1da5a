# expect: 2
# message: select
# at: 8:53
vtm: 1
name: select_unit_mismatch
components:
  blk: {type: thermal_mass, C: "1 kJ/K", T0: "300 K"}
  q:   {type: select, condition: time, a: "5 W", b: blk.T}
  h:   {type: heat_source, node: blk, Q: q.y}
