vtm: 1
name: truck_cooling_return
description: The mechanical fan and pump of model.yaml on the way back (return_road.yaml).
include: [model.yaml, return_road.yaml]
components: {}
outputs:
  traces:
    file: truck_cooling_return.csv
    interval: "10 s"
    variables:
      - {var: v_truck.y, unit: km/h}
      - {var: elevation.y, unit: m}
      - {var: n_engine.y, unit: rpm}
      - {var: housing.T, unit: degC}
      - {var: jacket.T, unit: degC}
      - thermostat.opening
      - {var: radiator.Q, unit: kW}
      - {var: cac.Q, unit: kW}
      - {var: manifold.T, unit: degC}
      - radiator.cold.m_flow
      - pump.m_flow
      - {var: fan.speed, unit: rpm}
      - fan_drive.slip
      - {var: fan.power, unit: kW}
      - {var: pump.power, unit: kW}
      - {var: aux_load.y, unit: kW}
      - {var: brake_power.y, unit: kW}
      - {var: ret_heat.y, unit: kW}
      - {var: engine.power, unit: kW}
      - engine.fuel_rate
      - engine.fuel_used
  energy: {file: truck_cooling_return_energy.csv}
