# expect: 2
# message: plate and G go together
vtm: 1
name: ev_battery_plate_without_G
plugins: [ev]
tables:
  ocv: {x: {unit: "1", values: [0, 1]}, y: {unit: V, values: [3.2, 4.1]}}
  r: {x: {unit: "1", values: [0, 1]}, y: {unit: mOhm, values: [2, 1]}}
components:
  plate: {type: fixed_temperature, T: "25 degC"}
  cell: {type: battery, power: "10 kW", ocv: ocv, R: r, capacity: "50 A*h", C: "100 kJ/K", plate: plate, SOC0: 0.9, T0: "25 degC"}
