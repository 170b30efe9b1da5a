vtm: 1
name: vehicle_udds
description: >
  A 1500 kg passenger car driven over the UDDS cycle by the PI driver of the vehicle plugin,
  through a 5-speed gearbox shifted by speed (with hysteresis) and a final drive. Full
  accelerator is 250 N*m at the gearbox input, full brake 12 kN at the wheels. The gearbox
  and final drive losses heat 3 L of gear oil, which loses heat to 25 degC air. Road load
  Crr 0.009, CdA 0.65 m^2. The final drive's efficiency 0.975 is seed 002's (Table 13); the
  ratios and the windage table are a car's, not the seed's tractor's.
plugins: [vehicle]
tables:
  windage:                 # loss torque at the gearbox output (a car's, smaller than seed 002 B2)
    x: {unit: rpm, values: [0, 1000, 2000, 4000]}
    y: {unit: N*m, values: [0, 0.5, 1.2, 3.0]}
inputs:
  cycle:
    file: ../../data/cycles/fastsim_udds.csv
    time: {column: time_s, unit: s}
    columns: {speed: {column: speed_mps, unit: m/s}}
components:
  driver: {type: driver, target: cycle.speed, measured: car.v, kp: "1 s/m", ki: "0.5 1/m"}
  engine: {type: gain, input: driver.accel, k: "250 N*m"}
  brakes: {type: gain, input: driver.brake, k: "12000 N"}
  shift: {type: shift_schedule, speed: car.v,
          up: ["15 km/h", "30 km/h", "50 km/h", "70 km/h"],
          down: ["10 km/h", "22 km/h", "40 km/h", "60 km/h"]}
  gearbox: {type: gearbox, gear: shift.gear, ratios: [3.6, 2.1, 1.4, 1.0, 0.8],
            efficiency: [0.96, 0.965, 0.97, 0.98, 0.97], windage: windage,
            torque: engine.y, speed: final.speed_in, oil: oil}
  final: {type: final_drive, ratio: 3.9, efficiency: 0.975, torque: gearbox.torque_out,
          speed: car.wheel_speed, oil: oil}
  car: {type: vehicle, mass: "1500 kg", m_rot: "50 kg", Crr: 0.009, CdA: "0.65 m^2",
        torque: final.torque_out, brake_force: brakes.y, wheel_radius: "0.31 m"}
  oil: {type: thermal_mass, C: "5.4 kJ/K", T0: "25 degC"}
  air: {type: fixed_temperature, T: "25 degC"}
  case: {type: conductor, a: oil, b: air, G: "8 W/K"}
outputs:
  traces:
    file: vehicle_udds.csv
    interval: "1 s"
    variables: [{var: cycle.speed, unit: km/h}, {var: car.v, unit: km/h}, driver.e,
                driver.accel, driver.brake, shift.gear, gearbox.speed_in, car.x,
                car.P_traction, car.P_brake, gearbox.Q, final.Q, {var: oil.T, unit: degC}]
  energy: {file: vehicle_udds_energy.csv}
simulation: {start: 0, stop: "1369 s", rtol: 1e-7, atol: 1e-7}
