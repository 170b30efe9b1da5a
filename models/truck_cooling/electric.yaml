vtm: 1
name: truck_cooling_electric
description: >
  The truck cooling module of model.yaml with an electrically driven fan and water pump:
  their speeds are set from the coolant temperature at the thermostat instead of the
  crankshaft, and their power is drawn from the engine through the alternator. Seed 000
  (sections 1 and 4) asks exactly this: the fuel saving of electrically driven
  auxiliaries against today's crankshaft pump and viscous-clutch fan.
include: [model.yaml]
tables:
  # fan speed against the coolant temperature: the same band as the viscous clutch's
  # engagement (88 to 96 degC), so the two differ in the drive, not in the control
  # law; 2100 rpm at most (what the mechanical fan reaches at ~1730 engine rpm)
  efan_speed:
    x: {unit: degC, values: [88, 96]}
    y: {unit: rpm, values: [0, 2100]}
  # pump speed against the coolant temperature: 1000 rpm while the thermostat is shut
  # (enough for the bypass flow), 2300 rpm from 95 degC (about the mechanical pump's
  # speed at 1640 engine rpm), assumed
  epump_speed:
    x: {unit: degC, values: [82, 95]}
    y: {unit: rpm, values: [1000, 2300]}
components:
  pump_speed: {type: lookup, table: epump_speed, x: housing.T}
  # no clutch: the fan's motor turns it at the speed the controller asks for
  fan_drive:  {type: lookup, table: efan_speed, x: housing.T}
  fan:        {speed: fan_drive.y}
  # electric power from the crankshaft through the alternator: efficiency 0.70 (a 24 V
  # claw-pole alternator at its usual operating point, assumed) times 0.85 for motor and
  # controller (brushless, assumed): 0.595 shaft-to-shaft. (At most ~8 kW
  # electric on the climb, 5.8 kW fan and 1.2 kW pump at their shafts: more than a 24 V
  # alternator's 3-4 kW, so a larger generator is assumed.)
  pump_load:  {type: gain, input: pump.power, k: 1.6807}       # 1 / 0.595
  fan_load:   {type: gain, input: fan.power, k: 1.6807}
  # the losses of alternator and motors heat the air in the engine compartment
  drive_loss: {type: sum, inputs: [fan_load.y, pump_load.y, fan_power_neg.y, pump_power_neg.y]}
  fan_power_neg:  {type: gain, input: fan.power, k: -1}
  pump_power_neg: {type: gain, input: pump.power, k: -1}
  drive_heat: {type: heat_source, node: bay, Q: drive_loss.y}
outputs:
  traces:
    file: truck_cooling_electric.csv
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
      - {var: fan.power, unit: kW}
      - {var: pump.power, unit: kW}
      - {var: aux_load.y, unit: kW}
      - {var: brake_power.y, unit: kW}
      - {var: ret_heat.y, unit: kW}
      - {var: engine.power, unit: kW}
      - engine.fuel_rate
      - engine.fuel_used
  energy: {file: truck_cooling_electric_energy.csv}
