vtm: 1
name: truck_cooling
description: >
  Cooling module of a 40 t long-haul truck after seed 000 (Scania, "Simulating energy
  consumption of auxiliary units in heavy vehicles", section 4, Fig. 5): a coolant path
  and an air path built of alternating control volumes and flow models. Coolant: the
  pump (driven from the crankshaft) pushes the coolant through the engine and the
  retarder to the thermostat, which splits it between the radiator and the bypass.
  Air: ram pressure at the intake (eq. 7), the charge air cooler and then the radiator
  in series (cross-flow exchangers), the fan behind a viscous clutch, the engine
  compartment and the outlet (suction, eq. 7 again); the air volumes carry pressure and
  temperature as states (eq. 1-2), the flow models use eq. 3 (air) and eq. 4 (coolant),
  the pump and fan eq. 5 and 6. Charge air: the engine's air flow, heated by the
  compressor, through the charge air cooler into the manifold. The truck drives the
  NREL2VAIL mountain road (140 km, 1712 to 3384 m); the fan and pump shaft power is a
  load on the engine, so it costs fuel. This file is the mechanical variant (the seed's
  design); electric.yaml swaps in electrically driven fan and pump.
  Numbers the seed does not give are assumptions for a 40 t truck with a 13 L, 300 kW
  engine, each stated in a comment where it is used.
plugins: [ram_air, ice]
media:
  # 50 % water-glycol, cp(T) and rho(T) from data/media/water_glycol_50.csv (CoolProp MEG-50%)
  coolant: {kind: liquid, library: water_glycol_50, T_ref: "90 degC"}
  # seed 000 eq. 2: air as an ideal gas; cp(T) from data/media/air.csv
  air:     {kind: ideal_gas, library: air}
tables:
  # engine maps over speed x brake torque, from scripts/truck_cooling_drive (assumed 13 L,
  # 300 kW diesel; seed 000 section 4.2 uses test-cell tables it does not print)
  full_load: {file: full_load.csv, x_unit: rpm, y_unit: N*m}
  fuel_rate: {file: fuel_rate.csv, x_unit: rpm, y_unit: N*m, z_unit: kg/s}
  q_coolant: {file: q_coolant.csv, x_unit: rpm, y_unit: N*m, z_unit: kW}
  q_charge:  {file: q_charge.csv,  x_unit: rpm, y_unit: N*m, z_unit: kW}
  m_charge:  {file: m_charge.csv,  x_unit: rpm, y_unit: N*m, z_unit: kg/s}
  # the motored engine's friction torque against speed (the engine's `friction`)
  motoring:  {file: motoring.csv,  x_unit: rpm, y_unit: N*m}
  # heat per entrance temperature difference, from scripts/truck_cooling_tables
  # (cross-flow eps-NTU from an assumed design point; seed 000 Table 1: rig tests)
  radiator_gc: {file: radiator_gc.csv, x_unit: kg/s, y_unit: kg/s, z_unit: kW/K}
  cac_gc:      {file: cac_gc.csv,      x_unit: kg/s, y_unit: kg/s, z_unit: kW/K}
  # viscous clutch, electronically controlled: slip (1 - fan speed / input speed)
  # against the coolant temperature at the thermostat. Assumed: 0.85 when disengaged
  # (the residual drag of the silicone fluid turns the fan at 15 %), 0.03 when fully
  # engaged, the ramp from 88 to 96 degC. Seed 000 Table 1: "slip characteristics, rig test".
  clutch_slip:
    x: {unit: degC, values: [88, 96]}
    y: {unit: "1", values: [0.85, 0.03]}
  # the retarder's braking power allowed against the coolant temperature (assumed:
  # full below 95 degC, none at 105 degC; the rest goes to the service brakes)
  retarder_derate:
    x: {unit: degC, values: [95, 105]}
    y: {unit: "1", values: [1, 0]}
inputs:
  road:      # from scripts/truck_cooling_drive: the truck along NREL2VAIL
    file: road.csv
    time: {column: time_s, unit: s}
    columns:
      speed:     {column: speed_mps, unit: m/s}
      rpm:       {column: engine_rpm, unit: rpm}
      traction:  {column: traction_W, unit: W}
      retarder:  {column: retarder_W, unit: W}
      fuelling:  {column: fuelling, unit: "1"}
      elevation: {column: elevation_m, unit: m}
      p_amb:     {column: p_amb_Pa, unit: Pa}
      T_amb:     {column: T_amb_K, unit: K}
    interpolation: linear
components:
  # ================= the drive: what the cooling module reads of it =================
  # (forward.yaml takes these from a simulated truck instead of road.csv)
  n_engine:  {type: gain, input: road.rpm, k: 1}         # engine speed
  v_truck:   {type: gain, input: road.speed, k: 1}       # vehicle speed (ram air)
  elevation: {type: gain, input: road.elevation, k: 1}
  p_amb:     {type: gain, input: road.p_amb, k: 1}       # ambient pressure and temperature
  T_amb:     {type: gain, input: road.T_amb, k: 1}
  # ================= engine: load, fuel, heat =================
  # brake power = traction (from the drive) + the cooling auxiliaries' shaft load. On a
  # descent (road.fuelling 0) the truck's momentum drags the engine: it is asked for less
  # than its friction, so plugins/ice motors it at -friction(speed) (motoring.csv), the
  # fuel cut, half the friction work into the coolant (scripts/truck_cooling_drive's
  # assumption) and half out with the pumped air; the truck's momentum turns the
  # auxiliaries too. Fuelled, it is asked for at least 1 N*m (the maps' first fuelled
  # column; their 0 N*m column holds no fuel and no heat)
  aux_load:    {type: sum, inputs: [pump_load.y, fan_load.y]}
  brake_power: {type: sum, inputs: [road.traction, aux_load.y]}
  torque:      {type: quotient, u1: brake_power.y, u2: n_engine.y, k: "1 rad"}   # W/(rad/s) = N*m
  fuelled:     {type: max, inputs: [torque.y, "1 N*m"]}
  torque_req:  {type: select, condition: road.fuelling, threshold: 0.5, a: fuelled.y, b: "-10000 N*m"}
  engine:
    type: engine                 # plugins/ice: fuel, brake work, heat to coolant and charge air
    speed: n_engine.y
    torque: torque_req.y
    full_load: full_load
    fuel_rate: fuel_rate
    coolant: jacket              # seed 000 4.2: heat to the coolant from a table
    coolant_heat: q_coolant
    charge_air: boost            # seed 000 4.2: heat emitted through the charge air
    charge_air_heat: q_charge
    friction: motoring           # motored below 0 N*m: down to -friction, no fuel
    friction_coolant: 0.5
  # ================= coolant path (seed 000 Fig. 5) =================
  # ~45 L of coolant in all (assumed for a 13 L engine); the expansion tank fixes the pressure
  tank:   {type: volume, medium: coolant, V: "14 L", T0: "85 degC", reference: true, p0: "1.6 bar"}
  # water pump on the crankshaft, ratio 1.4 (assumed); eq. 5 with R1 = 3.2 Pa s^2
  # (2.5 bar at shut-off at 2660 rpm), R3 = 1.7e9 Pa s^2/m^6 (12 L/s free flow), eta 0.6
  pump_speed: {type: gain, input: n_engine.y, k: 1.4}
  pump:   {type: pump, from: tank, to: jacket, speed: pump_speed.y, R1: 3.2, R2: 0, R3: 1.7e9, efficiency: 0.6}
  pump_load: {type: gain, input: pump.power, k: 1}                     # straight off the crankshaft
  # engine water jacket; C_wall lumps the metal wetted by the coolant (~500 kg of iron,
  # 250 kJ/K, assumed; seed 000 Table 1: "heat capacitance, data sheet")
  jacket: {type: volume, medium: coolant, V: "16 L", T0: "85 degC", C_wall: "250 kJ/K"}
  # flow resistances, seed 000 eq. 4 (dp = c2|q|q + c1 q; assumed: ~0.8 bar over the
  # engine and 0.3 bar over the retarder at 5 L/s)
  engine_flow: {type: resistance, from: jacket, to: ret, c2: 3.0e9, c1: 1.0e5}
  ret:    {type: volume, medium: coolant, V: "5 L", T0: "85 degC", C_wall: "20 kJ/K"}
  ret_flow: {type: resistance, from: ret, to: housing, c2: 1.2e9}
  # retarder on the gearbox output: its braking power becomes heat in the coolant
  # (seed 000 4.2: "directly proportional to the braking power"), derated when hot
  ret_derate: {type: lookup, table: retarder_derate, x: housing.T}
  ret_heat:   {type: product, inputs: [road.retarder, ret_derate.y]}
  retarder:   {type: heat_source, node: ret, Q: ret_heat.y}
  # thermostat housing: the sensed coolant temperature. Opening 80 degC (seed 000 5:
  # the oscillations around 80 degC at the thermostat's opening), fully open 90 degC, a
  # 20 s wax element and 2 K of hysteresis between opening and closing (assumed; the
  # seed's own thermostat model had none and missed those oscillations)
  housing: {type: volume, medium: coolant, V: "2 L", T0: "85 degC"}
  thermostat: {type: thermostat, sensor: housing, T_open: "80 degC", T_full: "90 degC", tau: "20 s", hysteresis: "2 K"}
  main:   {type: valve, from: housing, to: radtop, c2: 0.6e9, opening: thermostat.opening, leakage: 0.005}
  bypass: {type: valve, from: housing, to: tank, c2: 2.5e9, opening: thermostat.closing, leakage: 0.02}
  radtop: {type: volume, medium: coolant, V: "4 L", T0: "85 degC"}
  # ================= air path (seed 000 Fig. 5) =================
  # air-side friction: seed 000 eq. 3, dp = c |q| m^e, as c_q (q = m / rho of the air
  # upwind: 0.96 kg/m^3 at 1712 m to 0.82 at 3384 m on this warm day)
  outside: {type: boundary, medium: air, p: p_amb.y, T: T_amb.y}
  # intake: ram pressure, eq. 7 (CD 0.5 assumed; seed 000 Table 1: slack parameter),
  # grille loss eq. 3 (50 Pa at 7 kg/s and 1.0 kg/m^3, dp ~ m^1.8: e = 0.8 assumed)
  intake:  {type: ram_air, from: outside, to: front, speed: v_truck.y, CD: 0.5, c_q: 1.51, e: 0.8}
  front:   {type: volume, medium: air, V: "0.05 m^3", p0: "82373 Pa", T0: "25 degC"}
  # charge air cooler and radiator in series on the air side: the air passes the CAC
  # first (seed 000 4.1); air-side dp eq. 3: 180 Pa (CAC) and 220 Pa (radiator) at
  # 7 kg/s and 1.0 kg/m^3, e = 0.8 (assumed)
  cac:
    type: heat_exchanger
    hot:  {from: boost, to: manifold, c: 25000, e: 1.8}      # ~10 kPa at 0.6 kg/s (assumed)
    cold: {from: front, to: mid, c_q: 5.42, e: 0.8}
    Gc: {lookup: cac_gc, x: cac.cold.m_flow, y: cac.hot.m_flow}
  mid:     {type: volume, medium: air, V: "0.03 m^3", p0: "82373 Pa", T0: "25 degC"}
  radiator:
    type: heat_exchanger
    hot:  {from: radtop, to: tank, c2: 1.5e9, c1: 1.0e5}     # ~0.4 bar at 5 L/s (assumed)
    cold: {from: mid, to: shroud, c_q: 6.63, e: 0.8}
    Gc: {lookup: radiator_gc, x: radiator.cold.m_flow, y: radiator.hot.m_flow}
  shroud:  {type: volume, medium: air, V: "0.05 m^3", p0: "82373 Pa", T0: "25 degC"}
  # fan, eq. 6: 750 mm, R1 = 0.0208 m^2 (800 Pa shut-off at 1875 rpm and 1.0 kg/m^3),
  # R3 = 8.0 (10 m^3/s free flow at 1875 rpm), efficiency 0.55 (all assumed)
  fan:     {type: fan, from: shroud, to: bay, speed: fan_drive.speed, R1: 0.0208, R2: 0, R3: 8.0, efficiency: 0.55}
  # mechanical: the clutch's input turns at 1.25 x engine speed (drive ratio, assumed); the
  # fan at that x (1 - slip); the engine gives the fan's torque at the input speed
  # (power_in = fan power / (1 - slip)), the slip loss heats the air around the clutch
  fan_pulley: {type: gain, input: n_engine.y, k: 1.25}
  fan_slip:   {type: lookup, table: clutch_slip, x: housing.T}
  fan_drive:  {type: fan_clutch, speed_in: fan_pulley.y, slip: fan_slip.y, load_power: fan.power, node: bay, tau: "10 s"}
  fan_load:   {type: gain, input: fan_drive.power_in, k: 1}
  bay:     {type: volume, medium: air, V: "0.4 m^3", p0: "82373 Pa", T0: "25 degC"}
  # engine compartment (150 Pa at 7 kg/s and 1.0 kg/m^3) and the outlet under the cab, whose suction is
  # eq. 7 with CD 0.15 (assumed; seed 000 Table 1: slack parameter)
  outlet:  {type: ram_air, from: bay, to: outside, speed: v_truck.y, CD: 0.15, c_q: 4.52, e: 0.8}
  # ================= charge air =================
  # the engine's air flow (m_charge.csv) through the compressor, which the engine's
  # charge-air heat (q_charge.csv) warms in `boost`, the CAC and the manifold into the
  # cylinders; the boost pressure is not modelled (the CAC's Gc depends on mass flows)
  compressor: {type: flow_source, from: air_in, to: boost, m_flow: {lookup: m_charge, x: n_engine.y, y: engine.torque}}
  air_in:   {type: boundary, medium: air, p: p_amb.y, T: T_amb.y}
  boost:    {type: volume, medium: air, V: "0.02 m^3", p0: "82373 Pa", T0: "25 degC"}
  manifold: {type: volume, medium: air, V: "0.015 m^3", p0: "82373 Pa", T0: "25 degC"}
  cylinders: {type: resistance, from: manifold, to: air_in, c: 2800, e: 2}   # 1 kPa at 0.6 kg/s
outputs:
  traces:
    file: truck_cooling.csv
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
  energy: {file: truck_cooling_energy.csv}
simulation: {start: 0, stop: "7506 s", rtol: 1e-4, atol: 1e-4}   # fuel within 2e-6 of rtol 1e-5, in half the time
