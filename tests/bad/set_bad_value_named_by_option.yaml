# expect: 2
# message: vtm: --set block.C=-5: 
# message: C must be > 0 J/K, not -5 J/K
# command: check
# args: --set block.C=-5
# after: ! grep -q "yaml:[0-9]*:[0-9]*: error" stderr.txt
vtm: 1
name: set_bad_value_named_by_option
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
