vtm: 1
name: racecar_cooling
description: >
  Race-car engine cooling with power derating (seed 001, Dallara/Claytex): a naturally
  aspirated engine driven by a Monza lap (vehicle speed, throttle and engine speed as a
  time series, as the seed's offline validation was, sec. 4) heats a coolant loop with two
  air/coolant radiators in parallel (the Case A test-bench table, Gc x entrance temperature
  difference, sec. 2.1 and Fig. 9) and an oil loop cooled by the coolant in a coolant/oil
  heat exchanger (Fig. 6); coolant and oil are lumped thermal capacities (sec. 3); the
  engine's power is derated against coolant and oil temperature (Fig. 5). This file is
  outing 3 of Fig. 13: 35 degC ambient, coolant and oil from 89 degC, 10 laps. Variants:
  outing1.yaml, outing2.yaml, radiator_minus15.yaml, radiator_plus15.yaml, lag.yaml.
  Every number without a seed reference is assumed: README.md, section racecar_cooling.
plugins: [ice]
media:
  coolant: {kind: liquid, library: water_glycol_50}   # data/media: held at its 100 degC values above
  oil:     {kind: liquid, library: engine_oil, T_ref: "110 degC"}
  air:     {kind: ideal_gas, library: air}
tables:
  # Gc [kW/K] of one radiator: rows air mass flow, columns coolant mass flow (seed 001 Case A x 0.3 m^2)
  radiator_gc: {file: ../../data/tables/radiator_case_a_gc.csv, x_unit: kg/s, y_unit: kg/s, z_unit: kW/K}
  full_load:    {file: full_load.csv, x_unit: rpm, y_unit: N*m}
  fuel_rate:    {file: fuel_rate.csv, x_unit: rpm, y_unit: "1", z_unit: g/s}
  heat_coolant: {file: heat_coolant.csv, x_unit: rpm, y_unit: "1", z_unit: kW}
  heat_oil:     {file: heat_oil.csv, x_unit: rpm, y_unit: "1", z_unit: kW}
  # allowed power fraction against temperature: seed 001 Fig. 5 shows the shape (full power,
  # then a linear cut above a limit) without numbers. Assumed: the coolant limit 108 degC and
  # slope 8 %/K were chosen so that outing 3 runs lap 1 underated and derates about 17 % in
  # its stabilized laps (Fig. 13); the oil limit 130 degC, 8 %/K, is a guess.
  derate_coolant:
    x: {unit: degC, values: [0, 108, 118]}
    y: {unit: "1", values: [1, 1, 0.2]}
  derate_oil:
    x: {unit: degC, values: [0, 130, 140]}
    y: {unit: "1", values: [1, 1, 0.2]}
inputs:
  lap:   # 10 laps of a representative Monza lap (make_data.py)
    file: lap.csv
    time: {column: time_s, unit: s}
    columns:
      speed:    {column: speed_kmh, unit: km/h}
      throttle: {column: throttle, unit: "1"}
      rpm:      {column: rpm, unit: rpm}
    interpolation: linear
components:
  # ---- study parameters ----
  ambient:        {type: gain, input: "35 degC", k: 1}      # air temperature
  radiator_scale: {type: gain, input: 1, k: 1}              # radiator core area / nominal
  # ---- engine ----
  eng:
    type: engine
    speed: lap.rpm
    throttle: lap.throttle
    full_load: full_load
    fuel_rate: fuel_rate
    LHV: "43 MJ/kg"
    coolant: jacket
    coolant_heat: heat_coolant
    oil: gallery
    oil_heat: heat_oil
    derate_coolant: derate_coolant
    derate_oil: derate_oil
  # ---- coolant loop: pump -> engine jacket -> two radiators in parallel -> oil cooler -> tank ----
  tank:   {type: volume, medium: coolant, V: "1 L", T0: "89 degC", reference: true, p0: "2 bar"}
  jacket: {type: volume, medium: coolant, V: "6 L", T0: "89 degC", C_wall: "130 kJ/K"}
  radout: {type: volume, medium: coolant, V: "2 L", T0: "89 degC"}
  pump_flow: {type: product, inputs: [lap.rpm], k: "0.00027 kg/s/rpm"}   # 140 L/min at 9000 rpm
  pump:   {type: flow_source, from: tank, to: jacket, m_flow: pump_flow.y}
  rad1:
    type: heat_exchanger
    hot:  {from: jacket, to: radout, c2: 1.73e9}     # 17.3 mbar at 60 L/min (Case A)
    cold: {from: air1, to: air_out, c: 50, e: 2}
    Gc: gc1.y
  rad2:
    type: heat_exchanger
    hot:  {from: jacket, to: radout, c2: 1.73e9}
    cold: {from: air2, to: air_out, c: 50, e: 2}
    Gc: gc2.y
  gc1_table: {type: lookup, table: radiator_gc, x: air_base.y, y: rad1.hot.m_flow}
  gc2_table: {type: lookup, table: radiator_gc, x: air_base.y, y: rad2.hot.m_flow}
  gc1: {type: product, inputs: [gc1_table.y, radiator_scale.y]}
  gc2: {type: product, inputs: [gc2_table.y, radiator_scale.y]}
  oil_cooler:
    type: heat_exchanger
    hot:  {from: gallery, to: sump, c2: 2.0e9}
    cold: {from: radout, to: tank, c2: 1.0e9}
    Gc: "1.8 kW/K"
  # ---- oil loop: pump -> engine gallery -> oil cooler -> sump ----
  sump:    {type: volume, medium: oil, V: "4 L", T0: "89 degC", reference: true, p0: "3 bar", C_wall: "30 kJ/K"}
  gallery: {type: volume, medium: oil, V: "2 L", T0: "89 degC"}
  oil_flow: {type: product, inputs: [lap.rpm], k: "0.000126 kg/s/rpm"}   # 80 L/min at 9000 rpm
  oil_pump: {type: flow_source, from: sump, to: gallery, m_flow: oil_flow.y}
  # ---- air through the radiators: face velocity = 0.08 x vehicle speed (assumed duct ratio) ----
  air_base: {type: product, inputs: [lap.speed], k: "0.02832 kg/m"}   # 1.18 kg/m^3 x 0.08 x 0.3 m^2
  air_flow: {type: product, inputs: [air_base.y, radiator_scale.y]}
  air_in:  {type: boundary, medium: air, p: "1 atm", T: ambient.y}
  air_out: {type: boundary, medium: air, p: "1 atm", T: ambient.y}
  air1:    {type: volume, medium: air, V: "0.005 m^3", p0: "1 atm", T0: "35 degC"}
  air2:    {type: volume, medium: air, V: "0.005 m^3", p0: "1 atm", T0: "35 degC"}
  fan1:    {type: flow_source, from: air_in, to: air1, m_flow: air_flow.y}
  fan2:    {type: flow_source, from: air_in, to: air2, m_flow: air_flow.y}
outputs:
  traces:
    file: racecar_cooling.csv
    interval: "0.5 s"
    variables:
      - {var: jacket.T, unit: degC}
      - {var: gallery.T, unit: degC}
      - eng.derate
      - {var: eng.power, unit: kW}
      - {var: eng.power_lost, unit: kW}
      - {var: eng.Q_coolant, unit: kW}
      - {var: eng.Q_oil, unit: kW}
      - {var: rad1.Q, unit: kW}
      - {var: oil_cooler.Q, unit: kW}
      - {var: lap.speed, unit: km/h}
      - lap.throttle
      - eng.fuel_used
  energy: {file: racecar_cooling_energy.csv}
simulation: {stop: "955.465 s"}
