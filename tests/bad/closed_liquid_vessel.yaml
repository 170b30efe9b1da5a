# expect: 2
# message: connected to no flow element
# message: reference: true
# at: 9:3
vtm: 1
name: closed_liquid
media: {coolant: {kind: liquid, rho: 1040, cp: 3600}}
components:
  pot: {type: volume, medium: coolant, V: "1 L", T0: 300}
  stove: {type: heat_source, node: pot, Q: "1 kW"}
