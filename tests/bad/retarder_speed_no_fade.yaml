# expect: 2
# message: a retarder with a speed needs fade_speed
# at: 9:77
vtm: 1
name: retarder_speed_no_fade
plugins: [vehicle]
components:
  c: {type: thermal_mass, C: 1000, T0: 300}
  r: {type: retarder, demand: "10 kW", max_power: "100 kW", node: c, speed: "10 m/s"}
