# expect: 2
# message: p_set
# at: 11:3
vtm: 1
name: relief_valve_no_set
# a relief valve without its cracking pressure difference
media:
  diesel: {kind: liquid, rho: "830 kg/m^3", cp: "2000 J/(kg*K)"}
components:
  rail: {type: boundary, medium: diesel, p: "5 bar", T: "40 degC"}
  relief: {type: relief_valve, from: rail, to: tank, k: "1e9 Pa*s/m^3"}
  tank: {type: boundary, medium: diesel, p: "1 bar", T: "40 degC"}
