# expect: 2
# message: T0 must be > 0 K
# at: 7:49
vtm: 1
name: initial_temperature
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "-300 degC"}
