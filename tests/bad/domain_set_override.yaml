# expect: 2
# message: G must be >= 0 W/K, not -40 W/K
# args: --set skin.G=-40
vtm: 1
name: domain_set_override
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  amb: {type: fixed_temperature, T: "20 degC"}
  skin: {type: conductor, a: block, b: amb, G: "40 W/K"}
