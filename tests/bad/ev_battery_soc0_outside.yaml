# expect: 2
# message: SOC0
vtm: 1
name: ev_battery_soc0_outside
plugins: [ev]
tables:
  ocv: {x: {unit: "1", values: [0, 1]}, y: {unit: V, values: [3.2, 4.1]}}
  r: {x: {unit: "1", values: [0, 1]}, y: {unit: mOhm, values: [2, 1]}}
components:
  cell: {type: battery, power: "10 kW", ocv: ocv, R: r, capacity: "50 A*h", C: "100 kJ/K", SOC0: 1.2, T0: "25 degC"}
