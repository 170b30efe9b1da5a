# expect: 2
# message: an input of a sum takes K, but this gives W
# at: 8:36
vtm: 1
name: unit_sum_inputs
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  s: {type: sum, inputs: [block.T, "2 kW"]}
