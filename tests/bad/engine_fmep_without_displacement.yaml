# expect: 2
# message: fmep and displacement go together
vtm: 1
name: fmep_alone
plugins: [ice]
tables:
  full: {x: {unit: rpm, values: [1000, 2000]}, y: {unit: N*m, values: [1000, 1200]}}
  fuel:
    x: {unit: rpm, values: [1000, 2000]}
    y: {unit: N*m, values: [0, 1200]}
    z: {unit: kg/s, values: [[0.001, 0.01], [0.002, 0.02]]}
components:
  cool: {type: fixed_temperature, T: "90 degC"}
  eng: {type: engine, speed: "1500 rpm", torque: "-100 N*m", full_load: full, fuel_rate: fuel,
        coolant: cool, coolant_fraction: 0.3, fmep: "1 bar"}
simulation: {stop: 1}
