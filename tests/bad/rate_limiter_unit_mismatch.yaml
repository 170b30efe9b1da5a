# expect: 2
# message: Q takes W, but this gives K
# at: 9:42
vtm: 1
name: rate_limiter_unit_mismatch
components:
  blk: {type: thermal_mass, C: "1 kJ/K", T0: "300 K"}
  q:   {type: rate_limiter, input: blk.T, rate: "1 K/s"}
  h:   {type: heat_source, node: blk, Q: q.y}
