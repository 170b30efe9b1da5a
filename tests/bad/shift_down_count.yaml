# expect: 2
# message: give as many down speeds as up speeds (2), not 1
# at: 8:77
vtm: 1
name: shift_down_count
plugins: [vehicle]
components:
  s: {type: shift_schedule, speed: "10 m/s", up: ["5 m/s", "10 m/s"], down: ["3 m/s"]}
