# expect: 2
# message: table g: x_unit belongs to a table file
# at: 8:61
# x_unit on a table written out was silently ignored: its x stayed SI (exit 0).
vtm: 1
name: table_inline_x_unit
tables:
  g: {x: {values: [0, 100]}, y: {values: [40, 50]}, x_unit: degC}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: {lookup: g, x: block.T}}
simulation: {stop: "10 s"}
