# expect: 3
# message: gear 4 is not one of the 3 gears
vtm: 1
name: gearbox_gear_out_of_range
plugins: [vehicle]
components:
  oil: {type: thermal_mass, C: 1000, T0: 300}
  gb: {type: gearbox, gear: 4, ratios: [3, 2, 1], torque: 100, speed: 50, oil: oil}
simulation: {stop: 1}
