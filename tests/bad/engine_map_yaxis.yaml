# expect: 2
# message: fuel_rate: its y axis must be torque (N*m) or load
# at: 17:104
vtm: 1
name: engine_map_yaxis
plugins: [ice]
tables:
  full: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [200, 400]}}
  fuel: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [0, 400]}, z: {unit: kg/s, values: [[0.001, 0.005], [0.003, 0.015]]}}
  fuel1d: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: kg/s, values: [0.001, 0.01]}}
  fuel_temp: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: K, values: [300, 400]}, z: {unit: kg/s, values: [[0.001, 0.005], [0.003, 0.015]]}}
  bsfc: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: N*m, values: [0, 400]}, z: {unit: g/kWh, values: [[250, 250], [250, 250]]}}
  qc: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: "1", values: [0, 1]}, z: {unit: kW, values: [[50, 250], [150, 750]]}}
  dc_rpm: {x: {unit: rpm, values: [1000, 9000]}, y: {unit: "1", values: [1, 0.5]}}
components:
  cool: {type: thermal_mass, C: "50 kJ/K", T0: "90 degC"}
  eng: {type: engine, speed: "5000 rpm", full_load: full, coolant: cool, torque: "100 N*m", fuel_rate: fuel_temp, coolant_fraction: 0.3}
simulation: {stop: 10}
