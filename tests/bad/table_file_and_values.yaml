# expect: 2
# message: table g: x is given with file: a table comes from a file or from its values, not both
# at: 9:10
# The x values written beside file: were silently ignored (exit 0).
vtm: 1
name: table_file_and_values
tables:
  g: {file: g_ramp.csv, x_unit: s, y_unit: W/K,
      x: {values: [0, 1]}, y: {values: [40, 50]}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "10 s"}
