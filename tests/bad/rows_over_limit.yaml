# expect: 2
# message: would write 1e+12 rows, more than the limit of 10000000
# message: max_rows
# at: 16:35
# args: --out t.csv
# after: test ! -e t.csv
vtm: 1
name: rows_over_limit
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "1000 s"}
outputs:
  traces: {file: t.csv, interval: 1e-9, variables: [block.T]}
  energy: {file: e.csv}
