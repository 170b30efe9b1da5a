vtm-experiment: 1
# One KIT Seat Leon trip (OBD-II at 1 Hz, data/measured/kit_seat_leon/): the log's air
# mass flow, engine speed, vehicle speed and ambient temperature drive the model, and the
# coolant temperature ect_C is compared with the engine outlet (jacket.T). Any other trip
# of the data set, in the same columns, runs with
#   vtm compare models/passenger_car/model.yaml models/passenger_car/experiment.yaml --data TRIP.csv
# No window: the whole log counts, but for a logging freeze (mask: at the end; 2017-07-11
# forward-fills every column from 538 s to 1141 s, see docs/passenger_car.md).
name: kit_seat_leon_trip
data: {file: ../../data/measured/kit_seat_leon/kit_2017-07-06_Seat_Leon_KA_RT_Normal_1Hz.csv,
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
# A logging freeze: a run of rows in which every column repeats its text for 60 s or more
# (no real standstill of these trips keeps every column for over 12 s). Its stale coolant
# readings are missing samples and the drive columns are interpolated across it.
mask: {frozen: "60 s"}
