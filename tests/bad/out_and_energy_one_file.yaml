# expect: 2
# message: the traces would go to the same file
# args: --out x.csv --energy ./x.csv
# after: test ! -e x.csv
vtm: 1
name: out_and_energy_one_file
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
