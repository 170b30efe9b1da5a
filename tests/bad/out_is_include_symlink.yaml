# expect: 2
# message: out_include.yaml, read by the model
# args: --out link.yaml
# setup: printf "vtm: 1\ncomponents:\n  lamp: {type: heat_source, node: block, Q: \"1 kW\"}\n" > out_include.yaml && ln -s out_include.yaml link.yaml && cp out_include.yaml orig.yaml
# after: cmp out_include.yaml orig.yaml
vtm: 1
name: out_is_include_symlink
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
include: [out_include.yaml]
