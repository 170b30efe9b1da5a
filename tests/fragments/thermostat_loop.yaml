# A coolant loop whose thermostat (hysteresis 3 K) settles inside its band: the element
# opens past the point it then holds, and nothing chatters at the steady state
# (docs/guide.md, "Thermostat with hysteresis"). Made-up numbers.
vtm: 1
name: loop_h
media:
  coolant: {kind: liquid, rho: "1040 kg/m^3", cp: "3600 J/(kg*K)"}
components:
  tank: {type: volume, medium: coolant, V: "2 L", T0: "80 degC", reference: true, p0: "1.5 bar"}
  jacket: {type: volume, medium: coolant, V: "8 L", T0: "70 degC", heat: "20 kW", C_wall: "5 kJ/K"}
  radtop: {type: volume, medium: coolant, V: "3 L", T0: "70 degC"}
  pump: {type: flow_source, from: tank, to: jacket, m_flow: "1 kg/s"}
  thermo: {type: thermostat, sensor: jacket, T_open: "80 degC", T_full: "95 degC", tau: "5 s", hysteresis: "3 K"}
  main: {type: valve, from: jacket, to: radtop, c2: 3.0e9, opening: thermo.opening}
  bypass: {type: valve, from: jacket, to: tank, c2: 3.0e9, opening: thermo.closing}
  ret: {type: resistance, from: radtop, to: tank, c2: 1.0e9}
  amb: {type: fixed_temperature, T: "25 degC"}
  rad: {type: conductor, a: radtop, b: amb, G: "1500 W/K"}
outputs:
  traces: {interval: 100, variables: [thermo.opening, {var: jacket.T, unit: degC}]}
simulation: {start: 0, stop: 20000, rtol: 1e-6, atol: 1e-6}
