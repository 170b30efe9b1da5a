# expect: 2
# message: as torque or as throttle, not both
# at: 13:71
vtm: 1
name: engine_torque_and_throttle
plugins: [ice]
tables:
  full: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [200, 400]}}
  full_kw: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: kW, values: [20, 40]}}
  fuel: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [0, 400]}, z: {unit: kg/s, values: [[0.001, 0.005], [0.003, 0.015]]}}
components:
  cool: {type: thermal_mass, C: "50 kJ/K", T0: "90 degC"}
  eng: {type: engine, speed: "5000 rpm", torque: "100 N*m", throttle: 0.5, full_load: full, fuel_rate: fuel, coolant: cool, coolant_fraction: 0.3}
