# expect: 2
# message: hysteresis
# at: 9:89
vtm: 1
name: thermostat_hysteresis_degC
# a hysteresis written as "4 degC" is the absolute temperature 277.15 K: refused
components:
  blk: {type: thermal_mass, C: "1 kJ/K", T0: "350 K"}
  th: {type: thermostat, sensor: blk, T_open: "80 degC", T_full: "90 degC", hysteresis: "4 degC", tau: "2 s"}
