vtm-experiment: 1
# Trip 2017-07-06 of the KIT Seat Leon data set (the whole log counts).
name: trip_2017_07_06
data: {file: ../../../data/measured/kit_seat_leon/kit_2017-07-06_Seat_Leon_KA_RT_Normal_1Hz.csv,
       time: {column: t_s, unit: s}}
drive:
  trip:
    maf:   {column: maf_gps, unit: g/s}
    rpm:   {column: rpm, unit: rpm}
    speed: {column: vss_kmh, unit: km/h}
    amb:   {column: amb_C, unit: degC}
measure:
  # 1 K resolution: quantisation alone is 1/sqrt(12) = 0.29 K
  jacket.T: {column: ect_C, unit: degC, sigma: "0.29 K"}
initial:
  # a soaked or warm engine: metal and coolant start at the coolant sensor's reading
  head.T0:   {column: ect_C, unit: degC}
  block.T0:  {column: ect_C, unit: degC}
  jacket.T0: {column: ect_C, unit: degC}
  tank.T0:   {column: ect_C, unit: degC}
  radtop.T0: {column: ect_C, unit: degC}
