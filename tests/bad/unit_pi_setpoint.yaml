# expect: 2
# message: ctl (pi): setpoint (in the unit of measured) takes K, but this gives W
# at: 8:48
vtm: 1
name: unit_pi_setpoint
components:
  block: {type: thermal_mass, C: "50 kJ/K", T0: "20 degC", heat: ctl.y}
  ctl: {type: pi, measured: block.T, setpoint: "2 kW", kp: 100, ki: 1, limits: ["0 W", "5 kW"]}
