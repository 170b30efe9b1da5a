# expect: 2
# message: C must be > 0 J/K, not 0 kJ/K = 0 J/K
# at: 7:34
vtm: 1
name: capacity_zero
components:
  block: {type: thermal_mass, C: "0 kJ/K", T0: "20 degC"}
