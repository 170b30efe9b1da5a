# expect: 2
# message: Q takes W, but this gives
# at: 9:42
vtm: 1
name: quotient_unit_mismatch
components:
  blk: {type: thermal_mass, C: "1 kJ/K", T0: "300 K"}
  q:   {type: quotient, u1: "5 W", u2: blk.T}
  h:   {type: heat_source, node: blk, Q: q.y}
