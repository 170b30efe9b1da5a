vtm: 1
name: vehicle_nrel2vail
description: >
  The car of models/vehicle_udds driven by the PI driver over the measured NREL2VAIL mountain
  road (I-70 from Golden to Vail, NREL ADVISOR 2003: 140 km, 1.7 to 3.4 km elevation). The
  speed is the recorded one (`cycle`); the grade comes from the road's elevation against the
  distance the car itself has travelled (`road`, a table derived from the same recording by
  scripts/road_table), its slope taken over a 100 m window. Prints the energy at the wheels
  and where it went: brakes, rolling, aero, and the potential energy of the 800 m climb.
plugins: [vehicle]
tables:
  road: {file: ../../data/cycles/road_NREL2VAIL.csv, x_unit: m, y_unit: m}
inputs:
  cycle:
    file: ../../data/cycles/advisor_CYC_NREL2VAIL_with_elevation.csv
    time: {column: time_s, unit: s}
    columns:
      speed: {column: speed_kmh, unit: km/h}
      distance: {column: distance_m, unit: m}
      elevation: {column: elevation_m, unit: m}
components:
  driver: {type: driver, target: cycle.speed, measured: car.v, kp: "1 s/m", ki: "0.5 1/m"}
  traction: {type: gain, input: driver.accel, k: "6000 N"}
  brakes: {type: gain, input: driver.brake, k: "12000 N"}
  car: {type: vehicle, mass: "1500 kg", m_rot: "50 kg", Crr: 0.009, CdA: "0.65 m^2",
        rho_air: "0.95 kg/m^3", road: road, road_window: "100 m",
        force: traction.y, brake_force: brakes.y, wheel_radius: "0.31 m"}
outputs:
  traces:
    file: vehicle_nrel2vail.csv
    interval: "10 s"
    variables: [{var: cycle.speed, unit: km/h}, {var: car.v, unit: km/h}, driver.e, car.x,
                cycle.distance, car.elevation, cycle.elevation, car.grade,
                {var: car.P_traction, unit: kW}, {var: car.P_brake, unit: kW}]
  energy: {file: vehicle_nrel2vail_energy.csv}
simulation: {start: "10.8999 s", stop: "5692 s", rtol: 1e-6, atol: 1e-6}
