# expect: 2
# message: out_input.csv, read by the model
# args: --out out_input.csv --energy e.csv
# setup: printf "t,Q\n0,1000\n1000,3000\n" > out_input.csv && cp out_input.csv orig.csv
# after: cmp out_input.csv orig.csv
# after: test ! -e e.csv
vtm: 1
name: out_is_input
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: load.Q}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
inputs:
  load: {file: out_input.csv, time: {column: t, unit: s}, columns: {Q: {column: Q, unit: W}}}
