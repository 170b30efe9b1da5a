# expect: 2
# message: algebraic loop: l.y -> l.y
# at: 9:3
vtm: 1
name: loop_lookup_self
tables:
  t: {x: {values: [0, 10]}, y: {values: [1, 2]}}
components:
  l: {type: lookup, table: t, x: l.y}
outputs:
  traces: {file: loop.csv, interval: "10 s", variables: [l.y]}
simulation: {stop: "20 s"}
