# expect: 2
# message: fade_speed needs speed
# at: 9:82
vtm: 1
name: retarder_fade_no_speed
plugins: [vehicle]
components:
  c: {type: thermal_mass, C: 1000, T0: 300}
  r: {type: retarder, demand: "10 kW", max_power: "100 kW", node: c, fade_speed: "3 m/s"}
