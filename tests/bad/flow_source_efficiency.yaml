# expect: 2
# message: efficiency must be in (0, 1]
vtm: 1
name: bad_efficiency
media: {coolant: {kind: liquid, rho: 1040, cp: 3600}}
components:
  src: {type: flow_source, from: a, to: b, m_flow: 1, efficiency: 0}
  a: {type: boundary, medium: coolant, p: "2 bar", T: 300}
  b: {type: boundary, medium: coolant, p: "1 bar", T: 300}
