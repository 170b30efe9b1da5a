# expect: 2
# message: structurally singular: 5 of 6 can be matched
# message: s1.momentum, mid.mass, s2.momentum over-determine s1.m_flow, s2.m_flow
# message: mid.p
# at: 14:3
# Two liquid flow sources in series fix one flow twice and leave the pressure between
# them free: no values solve it (before: exit 3, "no consistent initial conditions" in
# tank.energy). Refused when the model is built, like any structurally singular system.
vtm: 1
name: structurally_singular
media:
  coolant: {kind: liquid, rho: "1040 kg/m^3", cp: "3600 J/(kg*K)"}
components:
  s1: {type: flow_source, from: tank, to: mid, V_flow: "20 L/min"}
  s2: {type: flow_source, from: mid, to: tank, V_flow: "20 L/min"}
  tank: {type: volume, medium: coolant, V: "2 L", T0: "80 degC", reference: true, p0: "1.5 bar"}
  mid: {type: volume, medium: coolant, V: "2 L", T0: "80 degC"}
simulation: {stop: 10}
