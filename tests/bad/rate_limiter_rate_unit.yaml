# expect: 2
# message: its rate is in
# at: 9:34
vtm: 1
name: rate_limiter_rate_unit
# a rate in W/s for an input that is a temperature (the rate is the input's unit per second)
components:
  blk: {type: thermal_mass, C: "1 kJ/K", T0: "300 K"}
  q: {type: rate_limiter, input: blk.T, rate: "10 W/s"}
  k: {type: product, inputs: [q.y], k: "1 W/K"}
  h: {type: heat_source, node: blk, Q: k.y}
