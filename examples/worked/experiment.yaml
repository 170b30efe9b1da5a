vtm-experiment: 1
name: bench_2026_11_12
data: {file: measured.csv, time: {column: t_s, unit: s}}
drive:                              # the model's bench input reads this log
  bench: {Q: {column: heater_W, unit: W}, T_air: {column: T_chamber_C, unit: degC}}
measure:                            # two type-T thermocouples, logged at 0.1 K resolution
  plate.T:  {column: T_plate_C, unit: degC, sigma: "0.05 K"}
  module.T: {column: T_module_C, unit: degC, sigma: "0.05 K"}
initial:                            # soaked overnight: both start at the chamber air
  plate.T0:  {column: T_chamber_C, unit: degC}
  module.T0: {column: T_chamber_C, unit: degC}
