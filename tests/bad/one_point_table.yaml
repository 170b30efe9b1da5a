# expect: 2
# message: a table needs at least two points per axis
# at: 8:28
# A table of one point cannot interpolate.
vtm: 1
name: one_point_table
tables:
  g: {x: {unit: K, values: [300]}, y: {unit: W/K, values: [40]}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
