# expect: 2
# message: a table needs at least two points per axis
# where: one_point.csv:2:1
# setup: printf 'T,G\n300,40\n' > one_point.csv
# A table file of one data row.
vtm: 1
name: one_point_table_file
tables:
  g: {file: one_point.csv, x_unit: K, y_unit: W/K}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
