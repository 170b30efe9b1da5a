vtm: 1
name: truck_cooling_forward_electric
description: >
  The cooling module of electric.yaml (electric fan and pump) in the truck of forward_drive.yaml,
  simulated forward with plugins/vehicle (driver, clutch, gearbox, final drive, retarder,
  vehicle on the road's grade) instead of road.csv's drive. The run goes on past the end
  of the road (139.7 km, reached at ~7850 s); scripts/truck_cooling_study reads the fuel
  used where car.x passes the end.
include: [electric.yaml, forward_drive.yaml]
plugins: [ram_air, ice, vehicle]
outputs:
  traces:
    file: truck_cooling_forward_electric.csv
    interval: "10 s"
    variables:
      - {var: v_truck.y, unit: km/h}
      - {var: target.y, unit: km/h}
      - car.x
      - {var: elevation.y, unit: m}
      - {var: n_engine.y, unit: rpm}
      - shift.gear
      - driver.accel
      - driver.brake
      - {var: housing.T, unit: degC}
      - thermostat.opening
      - {var: radiator.Q, unit: kW}
      - {var: cac.Q, unit: kW}
      - {var: fan.speed, unit: rpm}
      - {var: fan.power, unit: kW}
      - {var: pump.power, unit: kW}
      - {var: aux_load.y, unit: kW}
      - {var: engine.power, unit: kW}
      - {var: retarder.P, unit: kW}
      - engine.fuel_rate
      - engine.fuel_used
  energy: {file: truck_cooling_forward_electric_energy.csv}
simulation: {start: 0, stop: "8000 s", rtol: 3e-5, atol: 3e-5}   # energy residual 3e-5 of the fuel (1e-4 at rtol 1e-4)
