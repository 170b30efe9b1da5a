# expect: 2
# message: vtm: --set simulation.rtol=0: 
# message: must be positive
# args: --set simulation.rtol=0
vtm: 1
name: set_rtol_not_positive
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
