# expect: 3
# message: in component l (lookup): table t looked up at x = 30.0000000
# message: degC, outside its range 0 degC to 30 degC (extrapolation: error)
vtm: 1
name: extrapolation_error_lookup
tables:
  t: {x: {unit: degC, values: [0, 30]}, y: {unit: W, values: [1, 2]}, extrapolation: error}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC", heat: "1 kW"}
  l: {type: lookup, table: t, x: block.T}
outputs:
  traces: {file: ex.csv, interval: "10 s", variables: [l.y]}
simulation: {stop: "1000 s"}
