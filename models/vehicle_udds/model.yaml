vtm: 1
name: vehicle_udds
description: >
  A 1500 kg passenger car driven over the UDDS cycle by the PI driver of the vehicle
  plugin: full accelerator gives 5 kN at the wheels, full brake 12 kN. Road load
  Crr 0.009, CdA 0.65 m^2. Prints the tracking error and the energy at the wheels.
plugins: [vehicle]
inputs:
  cycle:
    file: ../../data/cycles/fastsim_udds.csv
    time: {column: time_s, unit: s}
    columns: {speed: {column: speed_mps, unit: m/s}}
components:
  driver: {type: driver, target: cycle.speed, measured: car.v, kp: "1 s/m", ki: "0.5 1/m"}
  traction: {type: gain, input: driver.accel, k: "5000 N"}
  brakes: {type: gain, input: driver.brake, k: "12000 N"}
  car: {type: vehicle, mass: "1500 kg", m_rot: "50 kg", Crr: 0.009, CdA: "0.65 m^2",
        force: traction.y, brake_force: brakes.y, wheel_radius: "0.31 m"}
outputs:
  traces:
    file: vehicle_udds.csv
    interval: "1 s"
    variables: [cycle.speed, car.v, driver.e, driver.accel, driver.brake, car.x, car.P_traction, car.P_brake]
  energy: {file: vehicle_udds_energy.csv}
simulation: {start: 0, stop: "1369 s", rtol: 1e-6, atol: 1e-6}
