# expect: 2
# message: the table must give ohm, not V
vtm: 1
name: ev_battery_table_unit
plugins: [ev]
tables:
  ocv: {x: {unit: "1", values: [0, 1]}, y: {unit: V, values: [3.2, 4.1]}}
components:
  cell: {type: battery, power: "10 kW", ocv: ocv, R: ocv, capacity: "50 A*h", C: "100 kJ/K", SOC0: 0.9, T0: "25 degC"}
