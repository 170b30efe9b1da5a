# expect: 2
# message: the table's y axis must be the cell temperature
vtm: 1
name: ev_battery_table_y_axis
plugins: [ev]
tables:
  ocv: {x: {unit: "1", values: [0, 1]}, y: {unit: V, values: [3.2, 4.1]}}
  r: {x: {unit: "1", values: [0, 1]}, y: {unit: A, values: [0, 100]}, z: {unit: mOhm, values: [[2, 2], [1, 1]]}}
components:
  cell: {type: battery, power: "10 kW", ocv: ocv, R: r, capacity: "50 A*h", C: "100 kJ/K", SOC0: 0.9, T0: "25 degC"}
