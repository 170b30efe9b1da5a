# expect: 2
# message: inputs must be a non-empty list
vtm: 1
name: product_no_inputs
components:
  blk: {type: thermal_mass, C: "1 kJ/K", T0: "300 K"}
  q:   {type: product, inputs: [], k: "2 W"}
  h:   {type: heat_source, node: blk, Q: q.y}
