# expect: 3
# message: in component q (quotient): divides by u2 = 0
vtm: 1
name: quotient_zero
components:
  blk: {type: thermal_mass, C: "1 kJ/K", T0: "300 K"}
  ng: {type: gain, input: time, k: -1}
  den: {type: sum, inputs: ["5 s", ng.y]}
  q: {type: quotient, u1: "1 J", u2: den.y}
  h: {type: heat_source, node: blk, Q: q.y}
simulation: {start: 0, stop: 10}
