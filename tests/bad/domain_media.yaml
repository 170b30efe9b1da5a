# expect: 2
# message: cp must be positive
# at: 7:42
vtm: 1
name: media
media:
  coolant: {kind: liquid, rho: 1050, cp: -3600}
components:
  v1: {type: volume, medium: coolant, V: "2 L", T0: "20 degC", reference: true}
