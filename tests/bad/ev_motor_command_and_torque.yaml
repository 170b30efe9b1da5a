# expect: 2
# message: give one of command (a fraction of the available torque) or torque
vtm: 1
name: ev_motor_command_and_torque
plugins: [ev]
tables:
  eff: {x: {unit: rpm, values: [0, 10000]}, y: {unit: N*m, values: [0, 300]}, z: {unit: "1", values: [[0.8, 0.9], [0.9, 0.95]]}}
components:
  mot: {type: motor, speed: "3000 rpm", command: 0.5, torque: "100 N*m", efficiency: eff, max_torque: "300 N*m", peak_power: "150 kW", continuous_power: "80 kW", C: "10 kJ/K", T0: "40 degC"}
