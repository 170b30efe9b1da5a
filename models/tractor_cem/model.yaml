vtm: 1
name: tractor_cem
description: >
  The cooling system of seed 002's tractor (A. Zora, "Building a comprehensive energy model for
  off-highway vehicles with emphasis on vehicle thermal control systems", dissertation, 2004):
  an 8.1 L turbocharged, air-to-air aftercooled diesel at full load; coolant loop with pump,
  thermostat and radiator; charge air cooler; transmission and hydraulic oil circuit (five pumps
  of Table 7, the oil cooler of Tables 8-9, heat of the PTO, transmission, differential and final
  drives of App. B, Table 13, eqs. 3-4); fuel circuit with the fuel cooler of Table 10; the
  Vistronic fan (the max of PI controllers, KP 120, KI 2, on toptank, intake manifold and oil
  cooler inlet temperatures, Tables 5-6, and the A/C two-state demand); grill recirculation
  (Table 12). The fuel energy balance is the thesis's eq. 2 with LHV 42.55 MJ/kg.
  Inputs: the test conditions (input `test`); each of the three tests of the thesis is a steady
  experiment (pto.yaml, axle.yaml, wind_tunnel.yaml). `vtm run` runs the PTO test's six
  readings as a time series (one per minute, then held) for an hour and writes the steady state.
  Every number without a seed citation is an ASSUMPTION, said so where it is written; the
  calibrated values (calibrated.yaml, scripts/tractor_cem_table) replace the marked ones.
media:
  # The thesis gives no properties but the oil's density at 97 degC (826.85 kg/m^3, eq. 9) and the
  # air's at 51 degC (eq. 8). The liquids take libvtm's property tables (data/media/*.csv, sources
  # in their headers) at the middle of the tests' temperatures, as constants. With the tables
  # themselves (library: transmission_oil, diesel) `vtm compare`, `vtm run` and, since sens.c keeps
  # the algebraic unknowns' sensitivities out of IDAS's error test (they jump where a temperature
  # crosses a table row), `vtm calibrate` too: the 11-parameter fit on library media converged in
  # 15 iterations, 98 runs (rmse 4.95 -> 1.0085; every value within 0.5 standard error of the
  # constants' fit), but the held-out wind-tunnel rmse was 2.42 against 2.14 with constants, and the
  # section-4 percentages move by up to 0.5 point: the fit stays on constants, which predict better.
  # (Measured on a copy with the three liquids as {kind: liquid, library: NAME}, by the vtm calibrate
  # command scripts/tractor_cem_table --calibrate runs, on 2026-12-23.)
  # The air, which has no state here, takes its table.
  coolant: {kind: liquid, rho: "1011.52 kg/m^3", cp: "3646.3 J/(kg*K)"}  # water_glycol_50 at 100 degC
  oil:     {kind: liquid, rho: "837.78 kg/m^3", cp: "2085.2 J/(kg*K)"}   # transmission_oil at 80 degC
  diesel:  {kind: liquid, rho: "807.41 kg/m^3", cp: "2031.3 J/(kg*K)"}   # diesel at 50 degC
  air:     {kind: ideal_gas, library: air}
tables:
  # --- transcribed from seed 002 (tables/*.csv, each with its citation) ---
  toptank_pto:   {file: tables/toptank_target_pto.csv, x_unit: rpm, y_unit: degC}     # Table 5
  toptank_nopto: {file: tables/toptank_target_nopto.csv, x_unit: rpm, y_unit: degC}   # Table 6
  oil_cooler_gc: {file: tables/oil_cooler_gc.csv, x_unit: kg/s, y_unit: kg/s, z_unit: kW/K}  # Table 9
  recirculation: {file: tables/recirculation.csv, x_unit: km/h, y_unit: K}            # Table 12
  pst_windage:   {file: tables/pst_windage.csv, x_unit: rpm, y_unit: N*m}             # App. B2
  pto_windage:   {file: tables/pto_windage.csv, x_unit: rpm, y_unit: N*m}             # App. B3
  gear_ratio:                                                                         # App. B1
    x: {unit: "1", values: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]}
    y: {unit: "1", values: [0.0863, 0.1156, 0.1538, 0.2061, 0.2311, 0.2664, 0.3095, 0.3569,
                            0.4121, 0.4751, 0.5519, 0.6364, 0.75, 1.0045, 1.3374, 1.7913]}
  gear_efficiency:                                                                    # App. B1
    x: {unit: "1", values: [1, 4, 5, 16]}
    y: {unit: "1", values: [0.951, 0.951, 0.97, 0.97]}
  # --- derived by scripts/tractor_cem_tables (the fuel cooler from Table 10 by eqs. 8-10; the
  # radiator, CAC and ram air ASSUMED, the thesis has no data for them) ---
  fuel_cooler_gc: {file: tables/fuel_cooler_gc.csv, x_unit: kg/s, y_unit: kg/s, z_unit: kW/K}
  radiator_gc:    {file: tables/radiator_gc.csv, x_unit: kg/s, y_unit: kg/s, z_unit: kW/K}
  cac_gc:         {file: tables/cac_gc.csv, x_unit: kg/s, y_unit: kg/s, z_unit: kW/K}
  fan_effective:  {file: tables/fan_effective.csv, x_unit: rpm, y_unit: km/h, z_unit: rpm}
inputs:
  # The test conditions. The experiments replace this file with their own data (drive: test);
  # `vtm run` reads the PTO test's six readings one minute apart (Table 17) and holds the last.
  test:
    file: ../../data/measured/tractor_cem/pto_test.csv
    time: {column: minute, unit: min}
    columns:
      rpm:       {column: engine_rpm, unit: rpm}
      wind:      {column: wind_kmh, unit: km/h}
      wind_sign: {column: wind_sign, unit: "1"}   # +1 head wind, -1 tail wind
      amb:       {column: amb_front_C, unit: degC} # the upwind ambient (Table 12's convention)
      amb_front: {column: amb_front_C, unit: degC} # the air at the engine's air filter (front)
      pto:       {column: pto, unit: "1"}         # 1: PTO engaged (Table 5 targets), 0: not (Table 6)
      ac:        {column: ac, unit: "1"}          # A/C on (1) or off (0)
      gear:      {column: gear, unit: "1"}        # PST gear (App. B1), used with the PTO off
      housing:   {column: housing, unit: "1"}     # 1: fuel from the 40 degC fuel housing
    interpolation: linear
components:
  # =========================== engine: eq. 2 ===========================
  # Full throttle at the test's speed (the tests hold 2200 rpm with the dyno; the thesis ran its
  # engine at full throttle). ASSUMED: the full-load brake torque does not change between 2138 and
  # 2214 rpm and falls linearly with the temperature of the air the engine breathes (the front
  # ambient, at its air filter), T_b = torque_base - derate x T_front (both calibrated; an ambient
  # derate as SAE J1349 corrects for); bsfc 211 g/kWh (a brake efficiency of 0.40, typical of such
  # an engine at rated power; the thesis took the fuel rate from its WAVE model); air-fuel ratio
  # 25. (Written with signal blocks, not plugins/ice's `engine`: that type integrates the fuel
  # used, a state that never settles, so a steady experiment cannot reach its steady state.)
  torque_base:  {type: product, inputs: [1], k: "1240 N*m"}                # calibrated; start 942 N*m at 25 degC
  derate:       {type: product, inputs: [test.amb_front], k: "-1.0 N*m/K"} # calibrated
  brake_torque: {type: sum, inputs: [torque_base.y, derate.y]}
  brake_power:  {type: product, inputs: [brake_torque.y, test.rpm], k: "1 rad^-1"}   # rad/s x N*m = W
  fuel_rate:    {type: product, inputs: [brake_power.y], k: "211 g/(kW*h)"}
  fuel_power:   {type: product, inputs: [fuel_rate.y], k: "42550560 J/kg"}  # LHV of No. 2 diesel (seed 002, eq. 2)
  # gas-to-metal heat (to the coolant): a fraction of the fuel power (calibrated; the thesis took
  # it from WAVE). It includes the engine oil's heat, which reaches the coolant in the engine.
  coolant_heat: {type: product, inputs: [fuel_power.y], k: 0.26}           # calibrated
  charge_flow:  {type: product, inputs: [fuel_rate.y], k: 25}              # ASSUMED air-fuel ratio
  # the rest of eq. 2: Q_fuel = P_brake + Q_gas-to-metal + Q_CAC-circuit, the CAC circuit's heat
  # split into what the charge air cooler takes and the exhaust
  minus_brake:   {type: gain, input: brake_power.y, k: -1}
  minus_coolant: {type: gain, input: coolant_heat.y, k: -1}
  minus_cac:     {type: gain, input: cac.Q, k: -1}
  exhaust_heat:  {type: sum, inputs: [fuel_power.y, minus_brake.y, minus_coolant.y, minus_cac.y]}
  # =========================== coolant loop ===========================
  # ASSUMED: pump 4 L/s at 2200 rpm, proportional to engine speed (the thesis gives no coolant
  # pump data; Table 7 is the oil circuit's); thermostat 82-92 degC (open in all three tests);
  # volumes (they do not change a steady state).
  jacket:     {type: volume, medium: coolant, V: "12 L", T0: "90 degC", heat: coolant_heat.y}
  top_tank:   {type: volume, medium: coolant, V: "4 L", T0: "90 degC"}     # measured: toptank
  bottom_tank: {type: volume, medium: coolant, V: "4 L", T0: "85 degC", reference: true, p0: "1.5 bar"}
  coolant_pump: {type: flow_source, from: bottom_tank, to: jacket, V_flow: coolant_pump_flow.y, efficiency: 0.6}
  coolant_pump_flow: {type: product, inputs: [test.rpm], k: "1.7362e-5 m^3/rad"}   # 4 L/s at 2200 rpm
  thermostat: {type: thermostat, sensor: jacket, T_open: "82 degC", T_full: "92 degC", tau: "10 s"}
  main_valve: {type: valve, from: jacket, to: top_tank, c2: 1.0e9, opening: thermostat.opening}
  bypass:     {type: valve, from: jacket, to: bottom_tank, c2: 1.0e9, opening: thermostat.closing}
  radiator:
    type: heat_exchanger
    hot:  {from: top_tank, to: bottom_tank, c2: 3.0e9}
    cold: {from: radiator_in, to: outside, c2: 0, c1: 28.86}
    Gc: {lookup: radiator_gc, x: radiator.cold.m_flow, y: radiator.hot.m_flow}
  # =========================== charge air ===========================
  # ASSUMED: compressor pressure ratio 2.5 (the thesis: "about 2.5 bar") at an efficiency of 0.72:
  # T2 = T1 (1 + (2.5^0.2857 - 1) / 0.72) = 1.4157 T1, T1 the front ambient (the engine's air
  # filter draws at the front of the hood, not through the grill screen). The charge air flows from
  # the compressor through the CAC into the engine (both boundaries: the intake manifold holds no
  # heat in a steady state); its pressure drop (a linear law c1 q, ~10 kPa: the pressure drop
  # does not enter the heat) sets the engine side's pressure so that the CAC passes exactly the
  # charge air flow.
  compressor_T: {type: gain, input: test.amb_front, k: 1.4157}
  compressor:   {type: boundary, medium: air, p: "2.5 bar", T: compressor_T.y}
  cac:
    type: heat_exchanger
    hot:  {from: compressor, to: engine_air, c2: 0, c1: 6.85e4}
    cold: {from: grill, to: outside, c2: 0, c1: 43.29}
    Gc: cac_gc.y
  cac_gc:       {type: product, inputs: [cac_gc_table.y], k: 1.0}             # calibrated scale
  cac_gc_table: {type: lookup, table: cac_gc, x: cac.cold.m_flow, y: cac.hot.m_flow}
  cac_dp:       {type: product, inputs: [charge_flow.y, compressor_T.y], k: "78.67 Pa*s/(kg*K)"}  # c1 m R T2 / p
  minus_cac_dp: {type: gain, input: cac_dp.y, k: -1}
  engine_air_p: {type: sum, inputs: ["2.5 bar", minus_cac_dp.y]}
  engine_air:   {type: boundary, medium: air, p: engine_air_p.y, T: "60 degC"}
  # intake manifold temperature: the CAC's outlet, T2 - Q / (m cp)
  cac_cooling:  {type: quotient, u1: cac.Q, u2: charge_flow.y, k: "0.00098814 kg*K/J"}  # 1 / cp, cp 1012 J/(kg K): air at 60-170 degC (data/media/air.csv)
  minus_cac_cooling: {type: gain, input: cac_cooling.y, k: -1}
  manifold:     {type: sum, inputs: [compressor_T.y, minus_cac_cooling.y]}              # measured: intake manifold
  # =========================== cooling air ===========================
  # Grill screen = upwind ambient + Table 12's recirculation (the thesis's method). ASSUMED layout:
  # oil cooler (0.546 x 0.357 m, chapter 4), combo cooler (fuel cooler 0.591 x 0.076 m + A/C
  # condenser, 0.591 x 0.305 m overall, chapter 4) and CAC (0.3 m^2) side by side in front of the
  # radiator (0.675 m^2, their sum), all the air through both rows at one face velocity v =
  # face_velocity x the effective fan speed (fan and ram air, tables/fan_effective.csv).
  # Each core's air side runs from a boundary to the outside, its pressure set so that its
  # resistance passes q = A v: a linear law dp = c1 q (the pressure drop does not enter the heat;
  # linear, the boundary's pressure is linear in the flow) with c1 = 100 Pa / (A x 7.7 m/s) for
  # the front cores, which share the grill's pressure p_amb + 100 Pa x v / 7.7 m/s; the radiator
  # gets all of their air, warmed by their heat (its inlet T_mix = T_grill + sum Q / (m cp)),
  # through c1 = 150 Pa / (0.675 m^2 x 7.7 m/s).
  wind_signed: {type: product, inputs: [test.wind, test.wind_sign]}
  recirc:  {type: lookup, table: recirculation, x: wind_signed.y}
  grill_T: {type: sum, inputs: [test.amb, recirc.y]}                         # measured: grill screen
  fan_eff_speed: {type: lookup, table: fan_effective, x: fan.y, y: wind_signed.y}
  face_velocity: {type: product, inputs: [fan_eff_speed.y], k: "0.03064 m/rad"}   # calibrated; start 7.7 m/s at 2400 rpm (Table 8 spans 6.16-8.4 m/s)
  grill_dp: {type: product, inputs: [face_velocity.y], k: "12.987 Pa*s/m"}   # 100 Pa x v / 7.7 m/s
  grill_p:  {type: sum, inputs: ["101325 Pa", grill_dp.y]}
  grill:    {type: boundary, medium: air, p: grill_p.y, T: grill_T.y}
  outside:  {type: boundary, medium: air, p: "101325 Pa", T: grill_T.y}
  # all the front air: rho_grill x 0.675 m^2 x v = (p_amb 0.675 / R) v / T_grill
  front_flow: {type: quotient, u1: face_velocity.y, u2: grill_T.y, k: "238.21 kg*K/m"}
  # ASSUMED: the A/C condenser rejects a calibrated heat while the A/C is on, into the combo
  # cooler's air (0.1803 m^2); the fuel cooler's strip lies behind it and gets that air.
  condenser_heat: {type: product, inputs: [test.ac], k: "4 kW"}     # calibrated
  combo_heat_T:   {type: product, inputs: [condenser_heat.y, grill_T.y], k: "1"}
  combo_dT:       {type: quotient, u1: combo_heat_T.y, u2: face_velocity.y, k: "1.5618e-5 s^2/(kg*m)"}   # Q R T / (p_amb 0.1803 m^2 v cp), R 287.12, cp 1006.5
  fuel_strip_T:   {type: sum, inputs: [grill_T.y, combo_dT.y]}
  fuel_strip:     {type: boundary, medium: air, p: grill_p.y, T: fuel_strip_T.y}
  front_heat: {type: sum, inputs: [oil_cooler.Q, cac.Q, fuel_cooler.Q, condenser_heat.y]}
  mix_dT:     {type: quotient, u1: front_heat.y, u2: front_flow.y, k: "0.00099354 kg*K/J"}  # 1 / cp, cp 1006.5 J/(kg K): air at 40-80 degC
  mix_T:      {type: sum, inputs: [grill_T.y, mix_dT.y]}
  radiator_dp: {type: product, inputs: [front_flow.y, mix_T.y], k: "0.08178 Pa*s/(kg*K)"}   # c1 m R T_mix / p_amb
  radiator_p: {type: sum, inputs: ["101325 Pa", radiator_dp.y]}
  radiator_in: {type: boundary, medium: air, p: radiator_p.y, T: mix_T.y}
  # =========================== oil circuit ===========================
  # The five reservoirs lumped into one sump (ASSUMED). The steering and transmission pump (Table 7:
  # 1.3 L/s at 2200 rpm) feeds the oil cooler; ASSUMED 20 bar, 2 bar of it across the cooler,
  # efficiency 0.85 (its (1 - eta) p q heats the oil at the pump, eq. 7; the rest heats it where
  # the pressure drops). The other pumps' hydraulic power (scavenge 1.3, charge 1.7, implement
  # 0.1 L/s, Table 7) becomes heat in the sump: calibrated, proportional to engine speed.
  sump:     {type: volume, medium: oil, V: "40 L", T0: "70 degC", reference: true, p0: "1 bar", heat: oil_heat.y}
  oil_pump: {type: flow_source, from: sump, to: oil_cooler_in, V_flow: oil_pump_flow.y, efficiency: 0.85}
  oil_pump_flow: {type: product, inputs: [test.rpm], k: "5.6428e-6 m^3/rad"}   # 1.3 L/s at 2200 rpm (Table 7)
  oil_cooler_in:  {type: volume, medium: oil, V: "2 L", T0: "70 degC"}    # measured: oil cooler inlet
  oil_cooler_out: {type: volume, medium: oil, V: "2 L", T0: "60 degC"}    # measured: oil cooler outlet
  oil_cooler:
    type: heat_exchanger
    hot:  {from: oil_cooler_in, to: oil_cooler_out, c2: 1.18e11}
    cold: {from: grill, to: outside, c2: 0, c1: 66.63}
    Gc: oil_cooler_Gc.y
  # Table 9 is rated at 97 degC oil (Table 8); colder oil is more viscous, its film conductance
  # lower: Gc = Table 9 x (1 + viscosity x (T_oil,in - 97 degC)), viscosity calibrated (ASSUMED
  # linear form; a film coefficient ~ mu^-0.47 on the oil side's third or so of the resistance
  # of such a core, with a transmission oil's mu(T), gives about 0.4 % per K).
  oil_cooler_table: {type: lookup, table: oil_cooler_gc, x: oil_cooler.cold.m_flow, y: oil_cooler.hot.m_flow}
  oil_cooler_dT: {type: sum, inputs: [oil_cooler_in.T, minus_97C.y]}
  minus_97C:     {type: product, inputs: [1], k: "-370.15 K"}
  oil_viscosity: {type: product, inputs: [oil_cooler_dT.y], k: "0.004 1/K"}   # calibrated
  oil_cooler_factor: {type: sum, inputs: [1, oil_viscosity.y]}
  oil_cooler_Gc: {type: product, inputs: [oil_cooler_table.y, oil_cooler_factor.y]}
  oil_return: {type: resistance, from: oil_cooler_out, to: sump, c2: 1.065e12}
  other_pumps: {type: product, inputs: [test.rpm], k: "26 W*s/rad"}            # calibrated; start 6 kW at 2200 rpm: Table 7 at 5, 20, 200 bar (scavenge, charge, implement)
  # --- drivetrain: torques and losses (App. B, Table 13, eqs. 3-4) ---
  # The engine's power less the fan drive, the A/C compressor (ASSUMED 4 kW while on) and the
  # hydraulic pumps goes to the PTO (PTO test) or the transmission (AXLE and wind-tunnel tests).
  # Fan drive: ASSUMED c_fan w_fan^2 w_engine (a fan's torque ~ speed^2 through a viscous drive
  # whose input turns with the engine: fan_clutch's input power for a fan power ~ w_fan^3), c_fan
  # from the air path assumed above: 250 Pa x 0.675 m^2 x 7.7 m/s / 0.5 (fan efficiency) = 2.6 kW
  # at 2400 rpm, with the engine at 2200 rpm. (Calibrated, it is not identified: the two tests'
  # torques are explained as well by the derate.)
  fan_drive_power: {type: product, inputs: [fan.y, fan.y, test.rpm], k: "1.80e-4 kg*m^2*rad^-3"}
  ac_power:        {type: product, inputs: [test.ac], k: "4 kW"}
  accessories: {type: sum, inputs: [fan_drive_power.y, ac_power.y, oil_pump.power, other_pumps.y]}
  minus_accessories: {type: gain, input: accessories.y, k: -1}
  shaft_power: {type: sum, inputs: [brake_power.y, minus_accessories.y]}
  shaft_torque: {type: quotient, u1: shaft_power.y, u2: test.rpm, k: "1 rad"}
  # PTO: gear 0.4545, efficiency 0.985 (App. B1); drive and clutch windage (App. B3)
  pto_speed:   {type: product, inputs: [test.pto, test.rpm], k: 0.4545}
  pto_wind_T:  {type: lookup, table: pto_windage, x: pto_speed.y}
  pto_gear_T:  {type: product, inputs: [test.pto, shaft_torque.y], k: 2.16722}  # 0.985 / 0.4545
  minus_pto_wind_T: {type: gain, input: pto_wind_T.y, k: -1}
  pto_torque:  {type: sum, inputs: [pto_gear_T.y, minus_pto_wind_T.y]}           # measured: PTO torque
  pto_gear_loss: {type: product, inputs: [test.pto, shaft_power.y], k: 0.015}   # (1 - 0.985) P
  pto_wind_loss: {type: product, inputs: [pto_wind_T.y, pto_speed.y], k: "1 rad^-1"}           # eq. 4
  # transmission (App. B1 gear ratio and efficiency, App. B2 windage at its output speed)
  minus_pto:  {type: gain, input: test.pto, k: -1}
  no_pto:     {type: sum, inputs: [1, minus_pto.y]}
  ratio:      {type: lookup, table: gear_ratio, x: test.gear}
  efficiency: {type: lookup, table: gear_efficiency, x: test.gear}
  trans_speed: {type: product, inputs: [no_pto.y, ratio.y, test.rpm]}
  trans_wind_T: {type: lookup, table: pst_windage, x: trans_speed.y}
  trans_gear_num: {type: product, inputs: [no_pto.y, efficiency.y, shaft_torque.y]}
  trans_gear_T: {type: quotient, u1: trans_gear_num.y, u2: ratio.y}
  minus_trans_wind_T: {type: gain, input: trans_wind_T.y, k: -1}
  trans_out_T: {type: sum, inputs: [trans_gear_T.y, minus_trans_wind_T.y]}
  # rear differential 5.2727, efficiency 0.98 (chapter 4), final drives 6.4286, 0.975 (Table 13):
  # torque on each rear final drive shaft = T 5.2727 x 0.98 x 6.4286 x 0.975 / 2
  axle_torque: {type: product, inputs: [trans_out_T.y], k: 16.1938}              # measured: axle torque
  inefficiency: {type: sum, inputs: [1, minus_eff.y]}
  minus_eff:  {type: gain, input: efficiency.y, k: -1}
  trans_gear_loss: {type: product, inputs: [no_pto.y, inefficiency.y, shaft_power.y]}   # eq. 3
  trans_wind_loss: {type: product, inputs: [trans_wind_T.y, trans_speed.y], k: "1 rad^-1"}            # eq. 4
  trans_out_power: {type: product, inputs: [trans_out_T.y, trans_speed.y], k: "1 rad^-1"}
  # differential loss (1 - 0.98) of the transmission's output into the oil (the differential
  # housing is one of the oil circuit's five reservoirs). The final drives' losses (Table 13) are
  # not: they are not among the reservoirs (ASSUMED: their heat leaves through the axle housings).
  axle_loss: {type: product, inputs: [trans_out_power.y], k: 0.02}
  oil_heat: {type: sum, inputs: [pto_gear_loss.y, pto_wind_loss.y, trans_gear_loss.y,
                                 trans_wind_loss.y, axle_loss.y, other_pumps.y]}
  # =========================== fuel circuit ===========================
  # Tank -> transfer and supply pumps -> (injectors: the burnt fuel is not modelled) -> excess and
  # leakage return -> fuel cooler -> tank. ASSUMED: return flow 4.7 L/min at 2200 rpm (Table 10's
  # lowest flow), proportional to engine speed. The pumps' heat (eq. 7) and the high-pressure
  # leakage's heat: calibrated, proportional to engine speed. The tank gains heat from the
  # transmission (a conductance to the sump: a HYPOTHESIS, calibrated; the thesis's tank gains
  # none, and its fuel cooler outlet missed by 4.4-6.1 %). The wind-tunnel test supplies the fuel
  # from the fuel housing at a constant 40 degC: the tank is then held at 40 degC by a large
  # conductance (housing = 1).
  tank:       {type: volume, medium: diesel, V: "50 L", T0: "45 degC", reference: true, p0: "1 bar"}
  fuel_pump:  {type: flow_source, from: tank, to: fuel_return, V_flow: fuel_pump_flow.y}
  fuel_pump_flow: {type: product, inputs: [test.rpm], k: "3.4001e-7 m^3/rad"}   # 4.7 L/min at 2200 rpm
  fuel_heat:  {type: product, inputs: [test.rpm], k: "2.6 W*s/rad"}            # calibrated; start 0.6 kW at 2200 rpm
  fuel_return: {type: volume, medium: diesel, V: "1 L", T0: "50 degC", heat: fuel_heat.y}   # measured: fuel cooler inlet
  fuel_cooler_out: {type: volume, medium: diesel, V: "0.5 L", T0: "40 degC"}                # measured: fuel cooler outlet
  fuel_cooler:
    type: heat_exchanger
    hot:  {from: fuel_return, to: fuel_cooler_out, c2: 1.0e10}
    cold: {from: fuel_strip, to: outside, c2: 0, c1: 289.2}
    Gc: {lookup: fuel_cooler_gc, x: fuel_cooler.cold.m_flow, y: fuel_cooler.hot.m_flow}
  fuel_back:  {type: resistance, from: fuel_cooler_out, to: tank, c2: 1.0e10}
  tank_heat:  {type: conductor, a: sump, b: tank, G: tank_heat_G.y}
  tank_heat_G: {type: product, inputs: [no_housing.y], k: "50 W/K"}   # calibrated; none with the housing
  minus_housing: {type: gain, input: test.housing, k: -1}
  no_housing: {type: sum, inputs: [1, minus_housing.y]}
  housing:    {type: fixed_temperature, T: "40 degC"}
  housing_link: {type: conductor, a: housing, b: tank, G: housing_G.y}
  housing_G:  {type: product, inputs: [test.housing], k: "1e5 W/K"}
  # =========================== Vistronic fan drive ===========================
  # The max of three PI controllers (KP 120, KI 2 in rpm per K: chapter 4) on the toptank (target
  # Table 5 with the PTO engaged, Table 6 without), the intake manifold (75 degC) and the oil
  # cooler inlet (90 degC), and the A/C demand (1200 rpm on, 650 rpm off), limited by what the
  # drive can give: fan_max x engine speed (calibrated: the axle test runs at it).
  # Limits +-3000 rpm: a demand may go below zero (the max picks the largest); a limit at 0 held a
  # controller at its limit exactly where its error is zero (an event storm). The anti-windup's
  # tracking time is pi's default, the integral time KP/KI = 60 s: held at a limit, u stays
  # KP |e| beyond it, well above KP times the temperatures' solver noise (0.4 rpm at rtol 1e-5),
  # which crossed the limit back and forth with the old default 0.01 s.
  toptank_target_pto:   {type: lookup, table: toptank_pto, x: test.rpm}
  toptank_target_nopto: {type: lookup, table: toptank_nopto, x: test.rpm}
  toptank_target: {type: select, condition: test.pto, threshold: 0.5, a: toptank_target_pto.y, b: toptank_target_nopto.y}
  pi_toptank:  {type: pi, measured: top_tank.T, setpoint: toptank_target.y, kp: "120 rpm/K", ki: "2 rpm/(K*s)",
                action: reverse, limits: ["-3000 rpm", "3000 rpm"], y0: "1500 rpm"}
  pi_manifold: {type: pi, measured: manifold.y, setpoint: "75 degC", kp: "120 rpm/K", ki: "2 rpm/(K*s)",
                action: reverse, limits: ["-3000 rpm", "3000 rpm"], y0: "0 rpm"}
  pi_oil:      {type: pi, measured: oil_cooler_in.T, setpoint: "90 degC", kp: "120 rpm/K", ki: "2 rpm/(K*s)",
                action: reverse, limits: ["-3000 rpm", "3000 rpm"], y0: "0 rpm"}
  fan_ac:     {type: select, condition: test.ac, threshold: 0.5, a: "1200 rpm", b: "650 rpm"}
  fan_demand: {type: max, inputs: [pi_toptank.y, pi_manifold.y, pi_oil.y, fan_ac.y]}
  fan_max:    {type: product, inputs: [test.rpm], k: 1.088}                    # calibrated; start: the AXLE test's fan / engine speed
  fan_cmd:    {type: min, inputs: [fan_demand.y, fan_max.y]}
  # the drive follows the demand with a lag (ASSUMED 3 s; it breaks the loop controller -> fan ->
  # air -> temperature -> controller, which has no state otherwise)
  fan:        {type: lag, input: fan_cmd.y, tau: "3 s"}                         # measured: fan speed
outputs:
  traces:
    file: tractor_cem.csv
    interval: "60 s"
    variables:
      - {var: test.rpm, unit: rpm}
      - {var: fan.y, unit: rpm}
      - {var: top_tank.T, unit: degC}
      - {var: manifold.y, unit: degC}
      - {var: oil_cooler_in.T, unit: degC}
      - {var: oil_cooler_out.T, unit: degC}
      - {var: fuel_return.T, unit: degC}
      - {var: fuel_cooler_out.T, unit: degC}
      - {var: grill_T.y, unit: degC}
      - {var: pto_torque.y, unit: N*m}
      - {var: axle_torque.y, unit: kN*m}
      - {var: brake_power.y, unit: kW}
      - {var: fuel_power.y, unit: kW}
      - {var: coolant_heat.y, unit: kW}
      - {var: cac.Q, unit: kW}
      - {var: exhaust_heat.y, unit: kW}
      - {var: radiator.Q, unit: kW}
      - {var: oil_cooler.Q, unit: kW}
      - {var: fuel_cooler.Q, unit: kW}
      - {var: oil_heat.y, unit: kW}
      - {var: fan_drive_power.y, unit: kW}
      - {var: face_velocity.y, unit: m/s}
      - {var: fuel_rate.y, unit: g/s}
  energy: {file: tractor_cem_energy.csv}
simulation: {start: 0, stop: "1 h", rtol: 1e-5, atol: 1e-5}
