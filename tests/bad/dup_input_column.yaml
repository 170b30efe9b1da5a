# expect: 2
# message: duplicate key 'Q' (first at 9:71)
# at: 9:96
# setup: printf 'time,Q,P\n0,10,20\n10,10,20\n' > two_cols.csv
# The same model-side column name twice (two CSV columns for one name).
vtm: 1
name: dup_input_column
inputs:
  load: {file: two_cols.csv, time: {column: time, unit: s}, columns: {Q: {column: Q, unit: W}, Q: {column: P, unit: W}}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
