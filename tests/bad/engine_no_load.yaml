# expect: 2
# message: no load: give torque
# at: 13:3
vtm: 1
name: engine_no_load
plugins: [ice]
tables:
  full: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [200, 400]}}
  full_kw: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: kW, values: [20, 40]}}
  fuel: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [0, 400]}, z: {unit: kg/s, values: [[0.001, 0.005], [0.003, 0.015]]}}
components:
  cool: {type: thermal_mass, C: "50 kJ/K", T0: "90 degC"}
  eng: {type: engine, speed: "5000 rpm", full_load: full, fuel_rate: fuel, coolant: cool, coolant_fraction: 0.3}
