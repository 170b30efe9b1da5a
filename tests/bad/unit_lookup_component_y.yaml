# expect: 2
# message: y (the table's y axis) takes K, but this gives W
# at: 11:52
vtm: 1
name: unit_lookup_component_y
tables:
  m2: {x: {unit: rpm, values: [0, 3000]}, y: {unit: degC, values: [0, 100]},
       z: {unit: W, values: [[0, 1], [2, 3]]}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC", heat: "1 kW"}
  map: {type: lookup, table: m2, x: "1000 rpm", y: block.heat}
