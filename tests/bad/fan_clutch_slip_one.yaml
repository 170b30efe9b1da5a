# expect: 2
# message: slip
# at: 9:58
vtm: 1
name: fan_clutch_slip_one
# a slip of 1 passes no torque (the slip heat P s / (1 - s) is unbounded): outside [0, 1)
components:
  body: {type: thermal_mass, C: "1 kJ/K", T0: "300 K"}
  clutch: {type: fan_clutch, speed_in: "2000 rpm", slip: 1, load_power: "100 W", node: body}
