# expect: 2
# message: dead_band
# at: 8:33
vtm: 1
name: dead_band_unit_mismatch
components:
  blk: {type: thermal_mass, C: "1 kJ/K", T0: "300 K"}
  q:   {type: dead_band, input: "5 W", limits: ["0 K", "10 K"]}
  h:   {type: heat_source, node: blk, Q: q.y}
