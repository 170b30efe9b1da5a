# expect: 2
# message: the volume-mass law c_q needs its exponent e
# at: 9:46
vtm: 1
name: c_q_without_e
media: {air: {kind: ideal_gas, molar_mass: "28.97 g/mol", cp: "1006 J/(kg*K)"}}
components:
  a: {type: boundary, medium: air, p: "101425 Pa", T: "25 degC"}
  r: {type: resistance, from: a, to: b, c_q: 5}
  b: {type: boundary, medium: air, p: "101325 Pa", T: "25 degC"}
simulation: {stop: 1}
