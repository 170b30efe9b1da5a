# expect: 2
# message: algebraic loop: a.y -> b.y -> a.y
# at: 7:3
vtm: 1
name: loop_sum_gain
components:
  a: {type: sum, inputs: [b.y, 1]}
  b: {type: gain, input: a.y}
outputs:
  traces: {file: loop.csv, interval: "10 s", variables: [a.y, b.y]}
simulation: {stop: "20 s"}
