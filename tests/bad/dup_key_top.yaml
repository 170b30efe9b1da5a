# expect: 2
# message: duplicate key 'simulation' (first at 11:1)
# at: 12:1
# A top-level section twice.
vtm: 1
name: dup_key_top
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
simulation: {stop: 10 s}
simulation: {stop: 1000 s}
