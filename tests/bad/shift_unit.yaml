# expect: 2
# message: an up speed (in the unit of speed)
# at: 8:54
vtm: 1
name: shift_unit
plugins: [vehicle]
components:
  s: {type: shift_schedule, speed: "100 rad/s", up: ["5 m/s", "10 m/s"], down: ["3 m/s", "8 m/s"]}
