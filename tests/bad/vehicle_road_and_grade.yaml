# expect: 2
# message: give either road (a table) or grade, not both
# at: 10:76
vtm: 1
name: vehicle_road_and_grade
plugins: [vehicle]
tables:
  road: {x: {unit: m, values: [0, 1000]}, y: {unit: m, values: [0, 20]}}
components:
  car: {type: vehicle, mass: 1500, Crr: 0.01, CdA: 0.7, road: road, grade: 0.02}
