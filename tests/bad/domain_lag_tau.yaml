# expect: 2
# message: tau must be > 0 s, not 0 s
# at: 8:44
vtm: 1
name: lag_tau
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC"}
  sensor: {type: lag, input: block.T, tau: "0 s"}
