# expect: 2
# message: give one efficiency for every gear or one per gear (3), not 2
# at: 9:63
vtm: 1
name: gearbox_efficiency_count
plugins: [vehicle]
components:
  oil: {type: thermal_mass, C: 1000, T0: 300}
  gb: {type: gearbox, gear: 1, ratios: [3, 2, 1], efficiency: [0.95, 0.96], torque: 100, speed: 50, oil: oil}
