# expect: 2
# message: road is a 1-D table: elevation against distance
# at: 11:63
vtm: 1
name: vehicle_road_2d
plugins: [vehicle]
tables:
  road: {x: {unit: m, values: [0, 1000]}, y: {unit: m, values: [0, 1]},
         z: {unit: m, values: [[0, 0], [20, 20]]}}
components:
  car: {type: vehicle, mass: 1500, Crr: 0.01, CdA: 0.7, road: road}
