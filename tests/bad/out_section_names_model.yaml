# expect: 2
# message: is the model file
# at: 15:18
# setup: cp out_section_names_model.yaml orig.yaml
# after: cmp out_section_names_model.yaml orig.yaml
vtm: 1
name: out_section_names_model
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
outputs:
  traces: {file: out_section_names_model.yaml, interval: "10 s", variables: [block.T]}
