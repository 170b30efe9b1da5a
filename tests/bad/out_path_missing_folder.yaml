# expect: 2
# message: traces file no_such_folder/t.csv: cannot be written: No such file or directory
# at: 8:26
# after: test ! -e e.csv
# A traces file in a folder that does not exist was found only when solving started:
# exit 5 with no place, after a summary line claiming a run.
vtm: 1
outputs: {traces: {file: no_such_folder/t.csv, interval: 1, variables: [block.T]}, energy: {file: e.csv}}
name: out_path_missing_folder
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "10 s"}
