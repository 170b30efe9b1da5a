# expect: 2
# message: medium coolant has no viscosity (a mu column in its table) for the viscosity correction
# at: 11:82
vtm: 1
name: media_visc_no_mu
media:
  coolant: {kind: liquid, rho: "1040 kg/m^3", cp: "3600 J/(kg*K)"}
components:
  tank: {type: volume, medium: coolant, V: "2 L", T0: "80 degC", reference: true}
  jacket: {type: volume, medium: coolant, V: "8 L", T0: "80 degC"}
  hose: {type: resistance, from: tank, to: jacket, c2: 3.0e9, c1: 1.0e5, T_visc: "90 degC"}
  back: {type: resistance, from: jacket, to: tank, c2: 3.0e9}
