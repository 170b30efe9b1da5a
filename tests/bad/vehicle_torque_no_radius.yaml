# expect: 2
# message: a traction torque needs wheel_radius
# at: 8:65
vtm: 1
name: vehicle_torque_no_radius
plugins: [vehicle]
components:
  car: {type: vehicle, mass: 1500, Crr: 0.01, CdA: 0.7, torque: "300 N*m"}
