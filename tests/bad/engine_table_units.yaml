# expect: 2
# message: full_load: its values must be a torque (N*m), not W
# at: 13:72
vtm: 1
name: engine_table_units
plugins: [ice]
tables:
  full: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [200, 400]}}
  full_kw: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: kW, values: [20, 40]}}
  fuel: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [0, 400]}, z: {unit: kg/s, values: [[0.001, 0.005], [0.003, 0.015]]}}
components:
  cool: {type: thermal_mass, C: "50 kJ/K", T0: "90 degC"}
  eng: {type: engine, speed: "5000 rpm", torque: "100 N*m", full_load: full_kw, fuel_rate: fuel, coolant: cool, coolant_fraction: 0.3}
