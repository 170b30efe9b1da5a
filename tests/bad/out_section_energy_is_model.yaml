# expect: 2
# message: energy balance file
# message: is the model file
# at: 15:18
# command: run
vtm: 1
name: out_section_energy_is_model
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
outputs:
  energy: {file: out_section_energy_is_model.yaml}
