vtm: 1
name: passenger_car
description: >
  Engine cooling of a petrol passenger car (Seat Leon, KIT OBD-II trips,
  data/measured/kit_seat_leon/) driven by what the OBD log holds: intake air
  mass flow, engine speed, vehicle speed and ambient temperature. Heat into
  the cylinder head is a share of the fuel power estimated from the air mass
  flow (stoichiometric AFR 14.7, LHV 43 MJ/kg) plus a part proportional to
  engine speed (friction); the head metal (fast) heats the coolant, the block
  metal (slow) hangs on the coolant. A belt-driven pump (flow proportional to
  engine speed) pushes the coolant through a wax thermostat to the radiator
  or through the bypass; the radiator (ETD table) gets ram air from the
  vehicle speed and an electric fan switched by the coolant temperature.
  The cabin heater takes what the climate control asks for (proportional to
  how far the ambient is below a set temperature) but no more than the
  heater core gives at the coolant temperature. Every state starts from the
  coolant temperature at the start (experiment.yaml `initial`).
media:
  coolant: {kind: liquid, rho: "1040 kg/m^3", cp: "3600 J/(kg*K)"}
  air:     {kind: ideal_gas, molar_mass: "28.97 g/mol", cp: "1006 J/(kg*K)"}
tables:
  ram_pressure:              # CD rho/2 v^2 at the grille, CD 0.3, rho 1.2 kg/m^3
    x: {unit: km/h, values: [0, 20, 40, 60, 80, 100, 120, 140, 160, 200, 250]}
    y: {unit: Pa, values: [0, 5.56, 22.2, 50.0, 88.9, 138.9, 200.0, 272.2, 355.6, 555.6, 868.1]}
    extrapolation: hold
  radiator_gc: {file: ../../data/tables/radiator_case_a_gc.csv, x_unit: kg/s, y_unit: kg/s, z_unit: kW/K}
inputs:
  trip:                      # replaced by the experiment's data (experiment.yaml `drive`)
    file: ../../data/measured/kit_seat_leon/kit_2017-07-06_Seat_Leon_KA_RT_Normal_1Hz.csv
    time: {column: t_s, unit: s}
    columns:
      maf:   {column: maf_gps, unit: g/s}
      rpm:   {column: rpm, unit: rpm}
      speed: {column: vss_kmh, unit: km/h}
      amb:   {column: amb_C, unit: degC}
    interpolation: linear
components:
  # ---- engine heat: a share of the fuel power plus friction ----
  fuel_power: {type: product, inputs: [trip.maf], k: "2.92517 MJ/kg"}   # MAF / 14.7 x 43 MJ/kg
  fuel_share: {type: gain, input: fuel_power.y, k: 0.1470}                # heat-to-coolant fraction
  friction:   {type: product, inputs: [trip.rpm], k: "2.229 W/rpm"}
  engine_heat: {type: sum, inputs: [fuel_share.y, friction.y]}
  combustion: {type: heat_source, node: head, Q: engine_heat.y}
  # ---- engine metal: head (fast) and block (slow) ----
  head:   {type: thermal_mass, C: "66.3 kJ/K", T0: "20 degC"}
  block:  {type: thermal_mass, C: "35.3 kJ/K", T0: "20 degC"}
  head_to_coolant:  {type: conductor, a: head, b: jacket, G: "3000 W/K"}
  block_to_coolant: {type: conductor, a: block, b: jacket, G: "8245 W/K"}
  ambient: {type: fixed_temperature, T: trip.amb}
  skin:    {type: conductor, a: block, b: ambient, G: "10 W/K"}
  # ---- coolant loop ----
  jacket: {type: volume, medium: coolant, V: "0.85 L", T0: "20 degC"}     # the sensor (ect_C)
  tank:   {type: volume, medium: coolant, V: "0.5 L", T0: "20 degC", reference: true, p0: "1.3 bar"}
  radtop: {type: volume, medium: coolant, V: "1.5 L", T0: "20 degC"}
  pump:   {type: flow_source, from: tank, to: jacket, m_flow: pump_flow.y}
  pump_flow: {type: product, inputs: [trip.rpm], k: "0.00015 kg/s/rpm"}
  thermostat: {type: thermostat, sensor: jacket, T_open: "87.8 degC", T_full: "99.7 degC", tau: "20 s"}
  main:   {type: valve, from: jacket, to: radtop, c2: 2.0e9, opening: thermostat.opening, leakage: 0.0077}
  bypass: {type: valve, from: jacket, to: tank, c2: 2.0e9, opening: thermostat.closing}
  radiator:
    type: heat_exchanger
    hot:  {from: radtop, to: tank, c2: 1.0e9}
    cold: {from: grille, to: underhood, c: 2.956, e: 2}
    Gc: {lookup: radiator_gc, x: radiator.cold.m_flow, y: radiator.hot.m_flow}
  # ---- air: ram pressure from the vehicle speed, a natural draft, the fan ----
  ram:      {type: lookup, table: ram_pressure, x: trip.speed}
  fan:      {type: switch, input: jacket.T, on_above: "100 degC", off_below: "95 degC", on: "150 Pa", off: "0 Pa"}
  grille_p: {type: sum, inputs: ["101325 Pa", "2 Pa", ram.y, fan.y]}
  grille:    {type: boundary, medium: air, p: grille_p.y, T: trip.amb}
  underhood: {type: boundary, medium: air, p: "101325 Pa", T: trip.amb}
  # ---- cabin heater: min(what the core gives, what the climate control asks) ----
  heater_lock: {type: gain, input: "13.8 degC", k: -1}                   # the core gives nothing below this
  core_dT:     {type: sum, inputs: [jacket.T, heater_lock.y]}
  core_pos:    {type: max, inputs: [core_dT.y, "0 K"]}
  core:        {type: product, inputs: [core_pos.y], k: "198.5 W/K"}      # heater core at full blower
  cabin_set:   {type: gain, input: "8.0 degC", k: 1}                    # heats below this ambient
  amb_neg:     {type: gain, input: trip.amb, k: -1}
  cabin_need:  {type: sum, inputs: [cabin_set.y, amb_neg.y]}            # T_set - T_amb
  need_pos:    {type: max, inputs: [cabin_need.y, "0 K"]}
  demand:      {type: product, inputs: [need_pos.y], k: "463.5 W/K"}      # climate control's ask
  heater:      {type: min, inputs: [core.y, demand.y]}
  heater_out:  {type: gain, input: heater.y, k: -1}
  heater_core: {type: heat_source, node: jacket, Q: heater_out.y}
outputs:
  traces:
    file: passenger_car.csv
    interval: "1 s"
    variables:
      - {var: jacket.T, unit: degC}
      - {var: head.T, unit: degC}
      - {var: block.T, unit: degC}
      - thermostat.opening
      - {var: radiator.Q, unit: kW}
      - {var: heater.y, unit: kW}
      - {var: engine_heat.y, unit: kW}
      - radiator.cold.m_flow
      - pump.m_flow
  energy: {file: passenger_car_energy.csv}
simulation: {start: 0, stop: "4971 s", rtol: 1e-5, atol: 1e-5}
