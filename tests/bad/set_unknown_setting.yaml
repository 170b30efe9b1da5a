# expect: 2
# message: vtm: --set simulation.stpo=5: 
# message: did you mean 'stop'
# command: check
# args: --set simulation.stpo=5
vtm: 1
name: set_unknown_setting
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
