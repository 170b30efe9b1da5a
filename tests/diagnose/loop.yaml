vtm: 1
name: loop
description: >
  Nominal model of the diagnose proofs (tests/diagnose.sh) and of the diagnose benchmark: an
  engine block heated by a drive column, a coolant loop with a wax thermostat splitting the
  flow between a bypass and a radiator, the radiator cooled by an air stream of driven mass
  flow and temperature. About twenty unknowns.
media:
  coolant: {kind: liquid, rho: "1040 kg/m^3", cp: "3600 J/(kg*K)"}
  air:     {kind: ideal_gas, molar_mass: "28.97 g/mol", cp: "1006 J/(kg*K)"}
tables:
  radiator_gc:
    x: {unit: kg/s, values: [0, 0.5, 1, 2]}
    y: {unit: W/K, values: [0, 350, 550, 800]}
inputs:
  load:
    file: loop_drive.csv
    time: {column: time, unit: s}
    columns: {Q: {column: Q_W, unit: W}, ambient: {column: Tamb_C, unit: degC},
              air: {column: air_kg_s, unit: kg/s}}
    interpolation: linear
components:
  tank:       {type: volume, medium: coolant, V: "2 L", T0: "20 degC", reference: true, p0: "1.5 bar"}
  jacket:     {type: volume, medium: coolant, V: "4 L", T0: "20 degC"}
  radtop:     {type: volume, medium: coolant, V: "2 L", T0: "20 degC"}
  pump:       {type: flow_source, from: tank, to: jacket, V_flow: "1.2 L/s"}
  thermostat: {type: thermostat, sensor: jacket, T_open: "80 degC", T_full: "90 degC", tau: "20 s"}
  main:       {type: valve, from: jacket, to: radtop, c2: 2.0e9, opening: thermostat.opening}
  bypass:     {type: valve, from: jacket, to: tank, c2: 4.0e9, opening: thermostat.closing}
  radiator:
    type: heat_exchanger
    hot:  {from: radtop, to: tank, c2: 1.6e9}
    cold: {from: air_box, to: air_out, c: 100, e: 2}
    Gc: {lookup: radiator_gc, x: radiator.cold.m_flow}
  block:      {type: thermal_mass, C: "60 kJ/K", T0: "20 degC"}
  engine:     {type: heat_source, node: block, Q: load.Q}
  walls:      {type: conductor, a: block, b: jacket, G: "900 W/K"}
  air_in:     {type: boundary, medium: air, p: "101325 Pa", T: load.ambient}
  fan:        {type: flow_source, from: air_in, to: air_box, m_flow: load.air}
  air_box:    {type: volume, medium: air, V: "0.02 m^3", p0: "101325 Pa", T0: "20 degC"}
  air_out:    {type: boundary, medium: air, p: "101325 Pa", T: "20 degC"}
simulation: {start: 0, stop: "3600 s", rtol: 1e-7, atol: 1e-7}
