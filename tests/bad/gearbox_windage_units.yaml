# expect: 2
# message: windage is a loss torque [N*m] against shaft speed [rad/s], but this table gives W against rad/s
# at: 10:54
vtm: 1
name: gearbox_windage_units
plugins: [vehicle]
tables:
  wd: {x: {unit: rpm, values: [0, 1000]}, y: {unit: W, values: [0, 100]}}
components:
  gb: {type: gearbox, gear: 1, ratios: [3], windage: wd, torque: 100, speed: 50}
