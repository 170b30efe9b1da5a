# expect: 0
# message: warning: --set block.T0=85: a bare number is SI, so this is 85 K
# message: 85 degC
# command: check
# args: --set block.T0=85
vtm: 1
name: set_bare_temperature_warns
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
