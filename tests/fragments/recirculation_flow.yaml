# Recirculation as a mass flow: a fraction r of the air the fan moves comes back from
# behind the cooling package (the hood outlet) to in front of it (the grill), as a
# flow_source from the outlet volume to the inlet volume with m_flow = r x fan.m_flow.
# The inlet then mixes (1 - r) ambient air with r outlet air:
#   T_inlet = (1 - r) T_ambient + r T_outlet   (cp constant; in enthalpy with cp(T))
# and the recirculated enthalpy stays inside the model (the energy balance closes).
# r = 0.1 and the air path (a 30 kW package, a fan) are made up for the test
# (tests/test_aux.c); r(v) as a table of wind speed would follow from seed 002 Table 12's
# grill temperature rise dT(v) as r = dT(v) / (T_outlet - T_ambient) at its test point.
vtm: 1
name: recirculation_flow
media:
  air: {kind: ideal_gas, molar_mass: "28.97 g/mol", cp: "1006 J/(kg*K)"}
components:
  ambient: {type: boundary, medium: air, p: "101325 Pa", T: "25 degC"}
  grill: {type: resistance, from: ambient, to: inlet, c: 20, e: 2}
  inlet: {type: volume, medium: air, V: "0.1 m^3", p0: "101325 Pa", T0: "25 degC"}
  core: {type: resistance, from: inlet, to: package, c: 150, e: 1.8}
  package: {type: volume, medium: air, V: "0.1 m^3", p0: "101325 Pa", T0: "25 degC", heat: "30 kW"}
  fan: {type: fan, from: package, to: outlet, speed: "2000 rpm", R1: 0.004, R2: 0, R3: 20, efficiency: 0.5}
  outlet: {type: volume, medium: air, V: "0.1 m^3", p0: "101325 Pa", T0: "25 degC"}
  hood: {type: resistance, from: outlet, to: exit, c: 60, e: 2}
  exit: {type: boundary, medium: air, p: "101325 Pa", T: "25 degC"}
  r: {type: gain, input: 0.1, k: 1}
  recirc_m: {type: product, inputs: [r.y, fan.m_flow]}
  recirculation: {type: flow_source, from: outlet, to: inlet, m_flow: recirc_m.y}
outputs:
  traces: {interval: 10, variables: [{var: inlet.T, unit: degC}, {var: outlet.T, unit: degC}, fan.m_flow, recirculation.m_flow]}
simulation: {start: 0, stop: 200, rtol: 1e-8, atol: 1e-8}
