# expect: 2
# message: a NUL byte
# where: nul.csv:3:4
# setup: printf 'time,Q\n0,10\n10,\0000\n' > nul.csv
# A NUL byte in a CSV (a binary or damaged file): refused at its place, not read as an end.
vtm: 1
name: csv_nul_byte
inputs:
  load: {file: nul.csv, columns: {Q: {column: Q, unit: W}}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
