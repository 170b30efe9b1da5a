# expect: 2
# message: traces file: the file name is empty
# at: 5:26
# An empty traces file name: exit 5 ": cannot write the traces", no place.
outputs: {traces: {file: "", interval: 1, variables: [block.T]}}
vtm: 1
name: out_path_empty
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "10 s"}
