# expect: 2
# message: needs the flow it forces
# at: 8:3
vtm: 1
name: no_setting
media: {coolant: {kind: liquid, rho: 1040, cp: 3600}}
components:
  src: {type: flow_source, from: a, to: b}
  a: {type: boundary, medium: coolant, p: "2 bar", T: 300}
  b: {type: boundary, medium: coolant, p: "1 bar", T: 300}
