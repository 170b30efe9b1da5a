# expect: 3
# message: efficiency 0 at
# message: is outside (0, 1]
vtm: 1
name: ev_motor_efficiency_zero
plugins: [ev]
tables:
  eff: {x: {unit: rpm, values: [0, 10000]}, y: {unit: N*m, values: [0, 300]}, z: {unit: "1", values: [[0, 0], [0.9, 0.95]]}}
components:
  mot: {type: motor, speed: "0 rpm", command: 0.5, efficiency: eff, max_torque: "300 N*m", peak_power: "150 kW", continuous_power: "80 kW", C: "10 kJ/K", T0: "40 degC"}
simulation: {stop: 1}
