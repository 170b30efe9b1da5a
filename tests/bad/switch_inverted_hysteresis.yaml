# expect: 2
# message: off_below must be below on_above
# at: 11:70
vtm: 1
name: switch_inverted_hysteresis
components:
  block: {type: thermal_mass, C: "10 kJ/K", T0: "30 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  loss: {type: conductor, a: block, b: amb, G: "10 W/K"}
  heater: {type: heat_source, node: block, Q: sw.y}
  sw: {type: switch, input: block.T, on_above: "40 degC", off_below: "60 degC", on: 0, off: 1000}
simulation: {stop: 5000}
