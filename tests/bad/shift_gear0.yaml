# expect: 2
# message: gear0 must be one of the gears 1..3, not 5
# at: 8:104
vtm: 1
name: shift_gear0
plugins: [vehicle]
components:
  s: {type: shift_schedule, speed: "10 m/s", up: ["5 m/s", "10 m/s"], down: ["3 m/s", "8 m/s"], gear0: 5}
