# expect: 2
# message: give one law: c_q (with e), c (with e) or c2 (and c1)
vtm: 1
name: c_q_and_c
media: {air: {kind: ideal_gas, molar_mass: "28.97 g/mol", cp: "1006 J/(kg*K)"}}
components:
  a: {type: boundary, medium: air, p: "101425 Pa", T: "25 degC"}
  r: {type: resistance, from: a, to: b, c_q: 5, c: 5, e: 2}
  b: {type: boundary, medium: air, p: "101325 Pa", T: "25 degC"}
simulation: {stop: 1}
