# expect: 2
# message: the table's x takes rad/s, but this gives K
# at: 12:67
vtm: 1
name: unit_lookup_inline_lagged
tables:
  fan_power: {x: {unit: rpm, values: [0, 3000]}, y: {unit: W, values: [0, 400]}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  sensed: {type: lag, input: block.T, tau: "5 s"}
  scaled: {type: gain, input: sensed.y, k: 1}
  fan: {type: heat_source, node: block, Q: {lookup: fan_power, x: scaled.y}}
