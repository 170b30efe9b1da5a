# expect: 0
# command: check
# args: --max-rows 20000000 --set skin.G=30
# A model over the row limit, raised by --max-rows, with a --set beside it: the --set
# was built (and refused for the row limit) before --max-rows was applied.
vtm: 1
name: set_with_max_rows
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
outputs:
  traces: {file: rows.csv, interval: "1e-4 s", variables: [block.T]}
simulation: {stop: "1000 s"}
