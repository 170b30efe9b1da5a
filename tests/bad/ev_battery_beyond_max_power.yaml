# expect: 3
# message: beyond the battery's maximum
# message: cell (battery)
vtm: 1
name: ev_battery_beyond_max_power
plugins: [ev]
tables:
  ocv: {x: {unit: "1", values: [0, 1]}, y: {unit: V, values: [3.2, 4.1]}}
  r: {x: {unit: "1", values: [0, 1]}, y: {unit: mOhm, values: [2, 1]}}
components:
  ramp: {type: product, inputs: [time], k: "1 kW/s"}
  cell: {type: battery, power: ramp.y, ocv: ocv, R: r, capacity: "50 A*h", C: "100 kJ/K", SOC0: 0.9, T0: "25 degC"}
simulation: {stop: 10}
