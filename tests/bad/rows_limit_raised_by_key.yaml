# expect: 0
# after: test "$(wc -l < t.csv)" = 102
vtm: 1
name: rows_limit_raised_by_key
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
outputs:
  traces: {file: t.csv, interval: "1 s", max_rows: 101, variables: [block.T]}
