# expect: 2
# message: give either V_flow or m_flow, not both
# at: 8:69
vtm: 1
name: two_settings
media: {coolant: {kind: liquid, rho: 1040, cp: 3600}}
components:
  src: {type: flow_source, from: a, to: b, V_flow: "1 L/s", m_flow: 1, efficiency: 0.5}
  a: {type: boundary, medium: coolant, p: "2 bar", T: 300}
  b: {type: boundary, medium: coolant, p: "1 bar", T: 300}
