# expect: 2
# message: input load: row 1 has 3 fields, the header 2
# where: long_row.csv:2:3
# setup: printf 'time,Q\n0,1,5\n10,2\n' > long_row.csv
# A row with a stray field was read by position and accepted (exit 0); the table reader
# refused the same file.
vtm: 1
name: input_row_field_count
inputs:
  load: {file: long_row.csv, columns: {Q: {column: Q, unit: W}}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC", heat: load.Q}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "10 s"}
