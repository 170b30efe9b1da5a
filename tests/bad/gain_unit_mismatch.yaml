# expect: 2
# message: Q takes W, but this gives (W/K)*((K)*(K))
# at: 11:42
# A gain's k joins its unit: k W/K times a K^2 signal is W*K, not a power.
vtm: 1
name: gain_unit_mismatch
components:
  blk: {type: thermal_mass, C: "1 kJ/K", T0: "300 K"}
  sq:  {type: product, inputs: [blk.T, blk.T]}
  g:   {type: gain, input: sq.y, k: "0.001 W/K"}
  h:   {type: heat_source, node: blk, Q: g.y}
