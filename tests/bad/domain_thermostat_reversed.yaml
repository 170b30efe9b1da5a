# expect: 2
# message: T_full must be > T_open (363.15 K), not 80 degC = 353.15 K
# at: 10:64
vtm: 1
name: thermostat_reversed
media:
  coolant: {kind: liquid, rho: 1050, cp: 3600}
components:
  v1: {type: volume, medium: coolant, V: "2 L", T0: "20 degC", reference: true}
  t: {type: thermostat, sensor: v1, T_open: "90 degC", T_full: "80 degC", tau: "10 s"}
