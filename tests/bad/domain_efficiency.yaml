# expect: 2
# message: efficiency must be in (0, 1], not 1.5
# at: 12:19
vtm: 1
name: efficiency
media:
  coolant: {kind: liquid, rho: 1050, cp: 3600}
components:
  v1: {type: volume, medium: coolant, V: "2 L", T0: "20 degC", reference: true}
  v2: {type: volume, medium: coolant, V: "2 L", T0: "20 degC"}
  p: {type: pump, from: v1, to: v2, speed: "3000 rpm", R1: 0.05, R3: 1e9,
      efficiency: 1.5}
  r: {type: resistance, from: v2, to: v1, c2: 1e9}
