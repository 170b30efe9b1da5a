# expect: 2
# message: energy balance file .: cannot be written: Is a directory
# at: 7:26
# after: test ! -e t.csv
# An output naming a folder: exit 5 without its place; the traces file was created.
vtm: 1
outputs: {energy: {file: .}, traces: {file: t.csv, interval: 1, variables: [block.T]}}
name: out_path_is_folder
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "10 s"}
