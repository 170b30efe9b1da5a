# expect: 2
# message: traces need file: PATH (or vtm run --out F)
# at: 7:19
# Traces with variables but no file ran with exit 0 and wrote nothing.
vtm: 1
name: out_traces_without_file
outputs: {traces: {interval: "1 s", variables: [block.T]}}
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "10 s"}
