# expect: 2
# message: p0 must be > 0 Pa, not -1 bar = -100000 Pa
# at: 10:85
vtm: 1
name: liquid_p0
media:
  coolant: {kind: liquid, rho: 1050, cp: 3600}
components:
  v1: {type: volume, medium: coolant, V: "2 L", T0: "20 degC"}
  v2: {type: volume, medium: coolant, V: "2 L", T0: "20 degC", reference: true, p0: "-1 bar"}
  r1: {type: resistance, from: v1, to: v2, c2: 1e9}
  r2: {type: resistance, from: v2, to: v1, c2: 1e9}
