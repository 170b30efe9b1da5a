# Recirculation of hot air at the grill against wind speed, as seed 002 models it
# (section 3 "Recirculation of Air Effect", Table 12): the grill-screen temperature is the
# ambient plus the estimated temperature difference of Table 12 at the wind speed
# (negative: tail wind, positive: head wind; linear between the points, zero from 3.5 km/h
# of head wind). The air entering the coolers comes from a boundary at that temperature.
# The air path behind it (a flow through a 10 kW core) is made up for the test
# (tests/test_aux.c): core T = T_amb + dT(v) + Q / (m cp).
vtm: 1
name: grill_recirculation
media:
  air: {kind: ideal_gas, molar_mass: "28.97 g/mol", cp: "1006 J/(kg*K)"}
tables:
  # seed 002 Table 12, "Estimated Temperature Difference": grill - ambient [K] against wind speed [km/h]
  recirculation:
    x: {unit: km/h, values: [-11.0, -9.0, -7.0, -5.0, -3.0, 0, 1.3, 1.4, 3.5, 4.2, 4.3, 5.1]}
    y: {unit: K, values: [11.9, 11.4, 9.8, 8.9, 6.5, 2.3, 0.8, 0.6, 0, 0, 0, 0]}
components:
  wind: {type: gain, input: "-4 km/h", k: 1}        # head wind positive (set with --set wind.input=...)
  grill_T: {type: sum, inputs: ["25 degC", {lookup: recirculation, x: wind.y}]}
  grill: {type: boundary, medium: air, p: "101325 Pa", T: grill_T.y}
  fan: {type: flow_source, from: grill, to: core, m_flow: "1 kg/s"}
  core: {type: volume, medium: air, V: "0.05 m^3", p0: "101325 Pa", T0: "25 degC", heat: "10 kW"}
  outlet: {type: resistance, from: core, to: ambient, c: 75, e: 2}
  ambient: {type: boundary, medium: air, p: "101325 Pa", T: "25 degC"}
outputs:
  traces: {interval: 10, variables: [{var: grill_T.y, unit: degC}, {var: core.T, unit: degC}]}
simulation: {start: 0, stop: 100, rtol: 1e-8, atol: 1e-8}
