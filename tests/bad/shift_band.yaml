# expect: 2
# message: down speed 2 (12) is not below up speed 2 (10): a shift would be undone at once
# at: 8:77
vtm: 1
name: shift_band
plugins: [vehicle]
components:
  s: {type: shift_schedule, speed: "10 m/s", up: ["5 m/s", "10 m/s"], down: ["3 m/s", "12 m/s"]}
