# expect: 2
# message: column 'Q' is in the header twice (fields 2 and 3)
# where: dup_header.csv:1:3
# setup: printf 'time,Q,Q\n0,10,20\n10,10,20\n' > dup_header.csv
# The same column name twice in a CSV header: which one would the model mean?
vtm: 1
name: dup_input_header
inputs:
  load: {file: dup_header.csv, time: {column: time, unit: s}, columns: {Q: {column: Q, unit: W}}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
