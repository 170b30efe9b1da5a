# expect: 2
# message: the windage torque must be 0 at zero speed (it is 1 N*m)
# at: 10:54
vtm: 1
name: gearbox_windage_at_zero
plugins: [vehicle]
tables:
  wd: {x: {unit: rpm, values: [0, 1000]}, y: {unit: N*m, values: [1, 5]}}
components:
  gb: {type: gearbox, gear: 1, ratios: [3], windage: wd, torque: 100, speed: 50}
