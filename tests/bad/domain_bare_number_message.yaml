# expect: 2
# message: block (thermal_mass): C must be > 0 J/K, not -5 J/K
# at: 8:34
# A bare number is SI: the message read "not -5 = -5 J/K".
vtm: 1
name: domain_bare_number_message
components:
  block: {type: thermal_mass, C: -5, T0: "20 degC"}
