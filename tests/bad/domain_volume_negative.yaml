# expect: 2
# message: V must be > 0 m^3
# at: 9:42
vtm: 1
name: volume_negative
media:
  coolant: {kind: liquid, rho: 1050, cp: 3600}
components:
  v1: {type: volume, medium: coolant, V: "-2 L", T0: "20 degC", reference: true}
  v2: {type: volume, medium: coolant, V: "2 L", T0: "20 degC"}
  r1: {type: resistance, from: v1, to: v2, c2: 1e9}
  r2: {type: resistance, from: v2, to: v1, c2: 1e9}
