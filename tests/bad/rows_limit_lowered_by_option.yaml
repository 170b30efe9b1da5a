# expect: 2
# message: would write 101 rows, more than the limit of 100
# args: --max-rows 100
vtm: 1
name: rows_limit_lowered_by_option
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
outputs:
  traces: {file: t.csv, interval: "1 s", variables: [block.T]}
