# expect: 2
# message: is the model file
# message: refusing to overwrite
# args: --out out_is_model.yaml
# setup: cp out_is_model.yaml orig.yaml
# after: cmp out_is_model.yaml orig.yaml
vtm: 1
name: out_is_model
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
