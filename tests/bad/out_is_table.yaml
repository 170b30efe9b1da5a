# expect: 2
# message: out_table.csv, read by the model
# args: --energy out_table.csv
# setup: printf "t,Q\n0,1000\n1000,3000\n" > out_table.csv && cp out_table.csv orig.csv
# after: cmp out_table.csv orig.csv
vtm: 1
name: out_is_table
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: {lookup: power, x: time}}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
tables:
  power: {file: out_table.csv, x_unit: s, y_unit: W}
