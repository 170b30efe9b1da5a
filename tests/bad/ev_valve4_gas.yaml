# expect: 2
# message: valve4 is for a liquid
vtm: 1
name: ev_valve4_gas
plugins: [ev]
media:
  air: {kind: ideal_gas, molar_mass: "28.97 g/mol", cp: "1006 J/(kg*K)"}
components:
  a: {type: boundary, medium: air, p: "1 bar", T: "25 degC"}
  b: {type: boundary, medium: air, p: "1 bar", T: "25 degC"}
  c: {type: boundary, medium: air, p: "1 bar", T: "25 degC"}
  d: {type: boundary, medium: air, p: "1 bar", T: "25 degC"}
  v: {type: valve4, a: a, b: b, c: c, d: d, c2: 1e10, position: 0}
