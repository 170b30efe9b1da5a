vtm: 1
name: car_udds
description: >
  A passenger car's engine cooling on the UDDS drive cycle from a cold start at 20 degC:
  engine block and coolant jacket, wax thermostat splitting the flow between the radiator
  and a bypass, belt-driven pump, radiator by the ETD method (test-bench table of seed 001),
  ram air at the grille (the ram_air plugin) and an electric fan switched with hysteresis.
  Engine heat rejection and pump speed follow the vehicle speed through tables.
plugins: [ram_air]
media:
  coolant: {kind: liquid, rho: "1040 kg/m^3", cp: "3600 J/(kg*K)"}
  air:     {kind: ideal_gas, molar_mass: "28.97 g/mol", cp: "1006 J/(kg*K)"}
tables:
  heat_rejection:            # engine heat into the block against vehicle speed
    x: {unit: km/h, values: [0, 20, 40, 60, 90]}
    y: {unit: kW, values: [3, 9, 14, 19, 27]}
  pump_speed:                # belt drive: pump speed against vehicle speed
    x: {unit: km/h, values: [0, 20, 50, 90]}
    y: {unit: rad/s, values: [100, 180, 260, 330]}
  radiator_gc: {file: tables/radiator_case_a_gc.csv, x_unit: kg/s, y_unit: kg/s, z_unit: kW/K}
inputs:
  cycle:
    file: cycles/fastsim_udds.csv
    time: {column: time_s, unit: s}
    columns: {speed: {column: speed_mps, unit: m/s}}
components:
  # coolant loop
  tank:    {type: volume, medium: coolant, V: "1.5 L", T0: "20 degC", reference: true, p0: "1.3 bar"}
  jacket:  {type: volume, medium: coolant, V: "3 L", T0: "20 degC"}
  radtop:  {type: volume, medium: coolant, V: "1 L", T0: "20 degC"}
  pump:    {type: pump, from: tank, to: jacket, speed: {lookup: pump_speed, x: cycle.speed},
            R1: 1.5, R2: 0, R3: 2.0e9, efficiency: 0.5}
  thermostat: {type: thermostat, sensor: jacket, T_open: "88 degC", T_full: "98 degC", tau: "10 s"}
  main:    {type: valve, from: jacket, to: radtop, c2: 2.0e9, opening: thermostat.opening}
  bypass:  {type: valve, from: jacket, to: tank, c2: 4.0e9, opening: thermostat.closing}
  radiator:
    type: heat_exchanger
    hot:  {from: radtop, to: tank, c2: 1.6e9}
    cold: {from: grille, to: plenum, c: 144, e: 1.575}
    Gc: {lookup: radiator_gc, x: radiator.cold.m_flow, y: radiator.hot.m_flow}
  # engine
  block:   {type: thermal_mass, C: "40 kJ/K", T0: "20 degC"}
  combustion: {type: heat_source, node: block, Q: {lookup: heat_rejection, x: cycle.speed}}
  walls:   {type: conductor, a: block, b: jacket, G: "1500 W/K"}
  ambient: {type: fixed_temperature, T: "20 degC"}
  skin:    {type: conductor, a: block, b: ambient, G: "15 W/K"}
  # air path
  outside: {type: boundary, medium: air, p: "101325 Pa", T: "20 degC"}
  intake:  {type: ram_air, from: outside, to: grille, speed: cycle.speed, CD: 0.5, c: 20, e: 2}
  grille:  {type: volume, medium: air, V: "0.02 m^3", p0: "101325 Pa", T0: "20 degC"}
  plenum:  {type: volume, medium: air, V: "0.02 m^3", p0: "101325 Pa", T0: "20 degC"}
  fan:     {type: fan, from: plenum, to: underhood, speed: fan_switch.y, R1: 0.004, R2: 0, R3: 15, efficiency: 0.4}
  underhood: {type: boundary, medium: air, p: "101325 Pa", T: "20 degC"}
  fan_switch: {type: switch, input: jacket.T, on_above: "100 degC", off_below: "95 degC", on: 250, off: 0}
outputs:
  traces:
    file: car_udds.csv
    interval: "10 s"
    variables:
      - {var: jacket.T, unit: degC}
      - {var: block.T, unit: degC}
      - thermostat.opening
      - pump.m_flow
      - radiator.hot.m_flow
      - radiator.cold.m_flow
      - {var: radiator.Q, unit: kW}
      - {var: combustion.Q, unit: kW}
      - fan.power
      - pump.power
  energy: {file: car_udds_energy.csv}
simulation: {start: 0, stop: "1369 s", rtol: 1e-6, atol: 1e-6}
