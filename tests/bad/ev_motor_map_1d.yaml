# expect: 2
# message: the efficiency map must be a 2-D table
vtm: 1
name: ev_motor_map_1d
plugins: [ev]
tables:
  eff: {x: {unit: rpm, values: [0, 10000]}, y: {unit: "1", values: [0.8, 0.9]}}
components:
  mot: {type: motor, speed: "3000 rpm", command: 0.5, efficiency: eff, max_torque: "300 N*m", peak_power: "150 kW", continuous_power: "80 kW", C: "10 kJ/K", T0: "40 degC"}
