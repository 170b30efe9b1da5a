# expect: 0
# command: check
# args: --set block.T0=358.15 --set heater.Q=85
# after: ! grep -q warning stderr.txt
vtm: 1
name: set_bare_kelvin_no_warning
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  heater: {type: heat_source, node: block, Q: "2 kW"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: "100 s"}
