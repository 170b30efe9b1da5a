# expect: 2
# message: is not a speed (m/s)
# at: 8:31
vtm: 1
name: driver_target_unit
plugins: [vehicle]
components:
  drv: {type: driver, target: "50 degC", measured: car.v, kp: 1, ki: 0.5}
  car: {type: vehicle, mass: 1500, Crr: 0.01, CdA: 0.7}
