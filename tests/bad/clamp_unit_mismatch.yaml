# expect: 2
# message: clamp
# at: 8:29
vtm: 1
name: clamp_unit_mismatch
components:
  blk: {type: thermal_mass, C: "1 kJ/K", T0: "300 K"}
  q:   {type: clamp, input: "5 W", limits: ["0 K", "10 K"]}
  h:   {type: heat_source, node: blk, Q: q.y}
