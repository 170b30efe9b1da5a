# expect: 2
# message: road is elevation [m] against distance [m], but this table gives m against s
# at: 10:63
vtm: 1
name: vehicle_road_units
plugins: [vehicle]
tables:
  road: {x: {unit: s, values: [0, 1000]}, y: {unit: m, values: [0, 20]}}
components:
  car: {type: vehicle, mass: 1500, Crr: 0.01, CdA: 0.7, road: road}
