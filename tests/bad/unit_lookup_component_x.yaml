# expect: 2
# message: fan_map (lookup): x (the table's x axis) takes rad/s, but this gives K
# at: 10:48
vtm: 1
name: unit_lookup_component_x
tables:
  fan_power: {x: {unit: rpm, values: [0, 3000]}, y: {unit: W, values: [0, 400]}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  fan_map: {type: lookup, table: fan_power, x: block.T}
