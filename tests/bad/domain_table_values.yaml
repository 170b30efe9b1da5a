# expect: 2
# message: G must be >= 0 W/K, not -5 W/K: table gtab has it at x = 0 K
# at: 11:48
vtm: 1
name: table_values
tables:
  gtab: {x: {unit: K, values: [0, 400]}, y: {unit: W/K, values: [-5, 40]}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: {lookup: gtab, x: block.T}}
